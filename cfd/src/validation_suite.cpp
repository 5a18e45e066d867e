// `sortsim validate cfd`: the air solver against published and analytic references. Cases marked
// fast run in the test suite (tests/cfd); the others only here.
#include "validation_cases.hpp"

namespace sortsim::cfd {

std::vector<validation::Case> validation_suite() {
  using namespace validation_cases;
  return {
      {"poiseuille", true, poiseuille},
      {"taylor_green", true, taylor_green},
      {"taylor_green_legendre", true, taylor_green_legendre},
      {"projection_divergence", true, divergence_free_projection},
      {"patch_switching", true, patch_switching},
      {"cavity_re100", false, cavity_re100},
      {"cavity_re100_legendre", false, cavity_re100_legendre},
      {"cavity_re100_semi_lagrangian", false, cavity_re100_semi_lagrangian},
      {"cavity_re400", false, cavity_re400},
      {"cavity_re1000", false, cavity_re1000},
      {"round_jet", false, round_jet},
  };
}

namespace {
const bool registered = validation::SuiteRegistry::add(
    {"cfd", "exact flows, projection, open faces, cavity, round jet", "", &validation_suite});
}

}  // namespace sortsim::cfd
