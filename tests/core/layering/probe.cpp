// The layering probe (scripts/check-layering --probe): compiled with exactly the flags of a
// target that links only the core module `time`. As it is, it must compile; with
// -DLAZO_PROBE_UPWARD it includes a header from further down the flow, which must not.
#ifdef LAZO_PROBE_UPWARD
#include "lazo/plan/plan.hpp"
#else
#include "lazo/time/instant.hpp"
#endif

int lazo_layering_probe() { return 0; }
