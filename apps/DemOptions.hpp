#pragma once
// Options and error handling shared by the subcommands that run the DEM (`rev`, `dem`).
#include "apps/InputChecks.hpp"
#include "batch/RevParams.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::apps {

struct DemOptions {
  batch::DemControls controls;
  int threads = 0;
  long long maxSteps = 20000000;
};

inline const char* contactPrecisionName(batch::ContactPrecision p) {
  return p == batch::ContactPrecision::fp32 ? "fp32" : "fp64";
}
inline batch::ContactPrecision contactPrecisionFromName(const std::string& name) {
  if (name == "fp64") return batch::ContactPrecision::fp64;
  if (name == "fp32") return batch::ContactPrecision::fp32;
  throw std::invalid_argument("precision '" + name + "': use fp64 or fp32");
}

// --precision fp64|fp32: arithmetic of the per-pair contact geometry (batch/RevParams.hpp).
inline void addPrecisionOption(CLI::App* cmd, batch::ContactPrecision& p) {
  cmd->add_option_function<std::string>(
         "--precision", [&p](const std::string& name) { p = contactPrecisionFromName(name); },
         "contact geometry in fp64, or fp32 (state and contact history stay fp64)")
      ->check(CLI::IsMember({"fp64", "fp32"}))
      ->default_str("fp64");
}

// --skin's help: what 0 means on each backend (RevBatch::defaultSkin).
inline std::string skinHelp() {
  std::ostringstream m;
  m << "Verlet skin / mean diameter (0: the backend's, " << batch::DemControls::kHostSkin
    << " on the host, " << batch::DemControls::kCudaSkin << " on Cuda)";
  return m.str();
}

// --kernel NAME=VALUE: one of the DEM kernel's variants and knobs (batch/KernelOptions.hpp),
// an integer. Their names and fields.
using KernelOptionField = int batch::KernelOptions::*;
inline const std::vector<std::pair<std::string, KernelOptionField>>& kernelOptionTable() {
  using K = batch::KernelOptions;
  static const std::vector<std::pair<std::string, KernelOptionField>> table = {
      {"pair_loop", &K::pairLoop},
      {"host_simd", &K::hostSimd},
      {"host_compact_pairs", &K::hostCompactPairs},
      {"pairs_per_disc", &K::pairsPerDisc},
      {"fixed_forces", &K::fixedForces},
      {"warp_sums", &K::warpSums},
      {"warp_sums_early_stop", &K::warpSumsEarlyStop},
      {"cuda_team_size", &K::cudaTeamSize},
      {"cuda_min_blocks", &K::cudaMinBlocks},
      {"cuda_shared_carveout", &K::cudaSharedCarveout},
      {"cuda_global_scratch", &K::cudaGlobalScratch}};
  return table;
}
// The field of NAME, nullptr for a name that is none of them.
inline KernelOptionField kernelOptionField(const std::string& name) {
  for (const auto& [n, field] : kernelOptionTable())
    if (name == n) return field;
  return nullptr;
}
inline std::string kernelOptionNames() {
  std::string all;
  for (const auto& entry : kernelOptionTable())
    all += (all.empty() ? "" : ", ") + entry.first;
  return all;
}
// Sets one NAME=VALUE; the error message, or "" where it was set.
inline std::string setKernelOption(batch::KernelOptions& k, const std::string& item) {
  const auto eq = item.find('=');
  const std::string name = trimmed(item.substr(0, eq));
  const auto field = kernelOptionField(name);
  if (eq == std::string::npos || !field)
    return "'" + item + "': NAME=VALUE with NAME one of " + kernelOptionNames() +
           " (batch/KernelOptions.hpp)";
  double v = 0;
  if (!parseFiniteNumber(item.substr(eq + 1), v) || v != std::floor(v) || std::fabs(v) > 1e6)
    return "'" + item + "': the value of " + name + " is an integer (e.g. " + name + "=0)";
  k.*field = static_cast<int>(v);
  return "";
}
inline void addKernelOption(CLI::App* cmd, batch::KernelOptions& k) {
  cmd->add_option_function<std::vector<std::string>>(
         "--kernel",
         [&k](const std::vector<std::string>& items) {
           for (const auto& item : items)
             setKernelOption(k, item);
         },
         "the DEM kernel's variants and tuning knobs, NAME=VALUE[,...] (benchmarks and tests; "
         "none changes the physics; batch/KernelOptions.hpp lists them)")
      ->delimiter(',')
      ->type_name("NAME=VALUE")
      ->check(CLI::Validator(
          [](std::string& item) {
            batch::KernelOptions scratch;
            return setKernelOption(scratch, item);
          },
          "NAME=VALUE"));
}

inline void addDemOptions(CLI::App* cmd, DemOptions& o) {
  auto& c = o.controls;
  cmd->add_option("--dt-factor", c.dtFactor, "time step / sqrt(m_min/k)")
      ->capture_default_str()
      ->check(positive());
  cmd->add_option("--damping", c.localDamping, "Cundall local damping coefficient in [0,1)")
      ->capture_default_str()
      ->check(finiteIn(0, 1, false, true));
  cmd->add_option("--inertial", c.inertialNumber,
                  "inertial number I = eps_dot a sqrt(rho/sigma0) of imposed increments")
      ->capture_default_str()
      ->check(positive());
  cmd->add_option("--tol-unbalanced", c.unbalancedTol, "equilibrium: mean |net force| / mean |f_n|")
      ->capture_default_str()
      ->check(finiteIn(0, 1, true, true));
  cmd->add_option("--tol-stress", c.stressTol, "equilibrium: |sigma - target| / sigma0")
      ->capture_default_str()
      ->check(finiteIn(0, 1, true, true));
  cmd->add_option("--skin", c.skin, skinHelp())->capture_default_str()->check(finiteIn(0, 2));
  cmd->add_option("--max-steps", o.maxSteps, "DEM steps allowed per stage and REV")
      ->capture_default_str()
      ->check(finiteIn(1, 1e15));
  cmd->add_option("--threads", o.threads, "OpenMP threads (0: Kokkos default)")
      ->check(finiteIn(0, 4096));
  addPrecisionOption(cmd, c.contactPrecision);
  addKernelOption(cmd, c.kernel);
}

// The loading rate of imposed increments against the quasi-static bound I <= 1e-4 of the
// paper (§3): above it a warning says what it costs; above the cap of the cell's stress
// servo (DemControls::maxServoInertial) the held stresses cannot follow, and it is refused.
inline void checkLoadingRate(const batch::DemControls& c) {
  const double I = c.inertialNumber;
  if (I > c.maxServoInertial) {
    std::ostringstream m;
    m << "--inertial " << I << " is above " << c.maxServoInertial
      << ", the fastest the cell's stress servo moves: the stresses held at sigma0 cannot "
         "follow; use at most 1e-4 (the quasi-static bound)";
    throw std::invalid_argument(m.str());
  }
  if (I > 1e-4)
    std::fprintf(stderr,
                 "femxdem: warning: --inertial %g is above the quasi-static bound 1e-4: the "
                 "response is rate-dependent (at 1e-4 the peak of a 400-disc REV is already "
                 "5.7 %% above its quasi-static value, docs/validation.md; faster, more)\n",
                 I);
}

// What a REV cannot follow, refused before its DEM runs: an increment of F that folds or
// flips the cell (det (F + dF) <= 0), or one whose largest component needs more DEM steps
// than --max-steps at the loading rate (RevBatch::impose spreads it over |dF| / (eps_dot dt)
// steps; strainPerStep = eps_dot dt).
inline void checkIncrement(const std::array<double, 4>& F, const std::vector<double>& grad,
                           double strainPerStep, long long maxSteps, double inertial) {
  const double F1[4] = {F[0] + grad[0], F[1] + grad[1], F[2] + grad[2], F[3] + grad[3]};
  const double det1 = F1[0] * F1[3] - F1[1] * F1[2];
  if (!(det1 > 0)) {
    std::ostringstream m;
    m << "--grad " << grad[0] << "," << grad[1] << "," << grad[2] << "," << grad[3]
      << " takes F to [" << F1[0] << " " << F1[1] << "; " << F1[2] << " " << F1[3]
      << "], det F = " << det1 << " <= 0: the cell would fold or flip; impose a smaller increment";
    throw std::invalid_argument(m.str());
  }
  double largest = 0;
  for (double g : grad)
    largest = std::max(largest, std::abs(g));
  const double steps = largest / strainPerStep;
  if (steps > static_cast<double>(maxSteps)) {
    std::ostringstream m;
    m << "--grad: an increment of " << largest << " at --inertial " << inertial << " takes "
      << std::llround(steps) << " DEM steps, more than --max-steps " << maxSteps
      << "; impose it in smaller increments (or raise --max-steps)";
    throw std::invalid_argument(m.str());
  }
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
