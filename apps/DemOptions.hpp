#pragma once
// Options and error handling shared by the subcommands that run the DEM (`rev`, `dem`).
#include "batch/RevParams.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>

namespace femxdem::apps {

struct DemOptions {
  batch::DemControls controls;
  int threads = 0;
  long long maxSteps = 20000000;
};

inline void addDemOptions(CLI::App* cmd, DemOptions& o) {
  auto& c = o.controls;
  cmd->add_option("--dt-factor", c.dtFactor, "time step / sqrt(m_min/k)")->capture_default_str();
  cmd->add_option("--damping", c.localDamping, "Cundall local damping coefficient in [0,1)")
      ->capture_default_str();
  cmd->add_option("--inertial", c.inertialNumber,
                  "inertial number I = eps_dot a sqrt(rho/sigma0) of imposed increments")
      ->capture_default_str();
  cmd->add_option("--tol-unbalanced", c.unbalancedTol, "equilibrium: mean |net force| / mean |f_n|")
      ->capture_default_str();
  cmd->add_option("--tol-stress", c.stressTol, "equilibrium: |sigma - target| / sigma0")
      ->capture_default_str();
  cmd->add_option("--skin", c.skin, "Verlet skin / mean diameter")->capture_default_str();
  cmd->add_option("--max-steps", o.maxSteps, "DEM steps allowed per stage and REV")
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "OpenMP threads (0: Kokkos default)");
}

inline void checkFinite(const char* name, double v) {
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string(name) + " must be a finite number");
}

// A subcommand body whose exceptions become one "femxdem: error: ..." line and exit 1.
template <class F> std::function<void()> guarded(F f) {
  return [f]() {
    try {
      f();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "femxdem: error: %s\n", e.what());
      throw CLI::RuntimeError(1);
    }
  };
}

} // namespace femxdem::apps
