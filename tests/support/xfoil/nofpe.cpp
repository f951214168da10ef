// LD_PRELOAD shim for running Debian's xfoil 6.99 in batch as a test peer: the
// package is built with floating-point traps, enabled at start-up by the
// gfortran runtime's _gfortran_set_fpe(), and dies with SIGFPE in OPER. This
// no-op keeps the default non-trapping IEEE behaviour.
extern "C" void _gfortran_set_fpe(int) {}
