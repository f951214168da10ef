// The engines behind open_job_store() (job_store.hpp); only job_store.cpp
// and the engines' own files include this.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "service/job_store.hpp"

namespace shearfoil::server {

// The fair tags of a batch (see job_store::submit): the distinct (client,
// priority) pairs of `jobs` in order of first appearance, and for each job
// the index of its pair; first_tag(pairs) answers each pair's first tag
// (the larger of the queue head's tag at that priority and one past the
// client's largest queued tag there); the jobs of a pair then count up from
// it in request order.
struct fair_key {
  std::string client;
  int priority = 0;
};
std::vector<std::int64_t> fair_tags(
    std::span<const new_job> jobs,
    const std::function<std::vector<std::int64_t>(const std::vector<fair_key>& keys)>& first_tag);

std::unique_ptr<job_store> open_sqlite_store(store_options options);    // job_store_sqlite.cpp
std::unique_ptr<job_store> open_postgres_store(store_options options);  // job_store_postgres.cpp

}  // namespace shearfoil::server
