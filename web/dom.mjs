// Small DOM helpers shared by the page's modules.
export const $ = (selector, root = document) => root.querySelector(selector);
export const $$ = (selector, root = document) => Array.from(root.querySelectorAll(selector));
export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
