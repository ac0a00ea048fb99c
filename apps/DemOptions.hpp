#pragma once
// Options shared by the subcommands that run REVs (`rev prepare|deform|tangent`): the DEM
// controls, thread count and step limit, and the error guard of subcommand callbacks.
#include "batch/RevParams.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <functional>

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

// A subcommand callback that reports exceptions as "femxdem: error: ..." and exit code 1.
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
