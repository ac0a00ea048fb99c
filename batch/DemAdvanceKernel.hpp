#pragma once
// One kernel launch advances every active REV of a batch through many DEM steps
// (docs/design.md, "The batch's layout"): one team per REV (one thread on the CPU backends, a
// thread block on Cuda). Each step: cell update (imposed rate or stress servo) -> neighbour rebuild
// when the skin is used up -> contact forces and Love-Weber stress (eq. 2) -> leapfrog integration
// with local damping -> equilibrium check every `checkEvery` steps. A REV that reaches equilibrium
// leaves the loop and costs nothing in later launches.
#include "batch/RevBatchData.hpp"
#include "kernels/CohesiveContactLaw.hpp"
#include "kernels/FixedPointSum.hpp"
#include "kernels/PeriodicCell.hpp"
// The host SIMD contact pass: not in translation units that nvcc compiles (there the host
// backend, used by the tests only, keeps the scalar loop).
#if !defined(__CUDACC__)
#include "kernels/MotionSimd.hpp"
#include "kernels/PairForcesSimd.hpp"
#define FEMXDEM_HOST_SIMD 1
#else
#define FEMXDEM_HOST_SIMD 0
#endif

#include <cstdint>
#include <type_traits>
#include <vector>

namespace femxdem::batch {

// Sums reduced over a REV's particles in one step.
template <class Real> struct StepSums {
  Real s[4] = {0, 0, 0, 0}; // sum of f (x) l, row-major
  Real sumFn = 0;           // sum |f_n| over touching contacts
  Real contacts = 0;
  Real netForce = 0; // sum |net force| + |torque| / r over particles
  KOKKOS_INLINE_FUNCTION StepSums& operator+=(const StepSums& o) {
    for (int c = 0; c < 4; ++c)
      s[c] += o.s[c];
    sumFn += o.sumFn, contacts += o.contacts, netForce += o.netForce;
    return *this;
  }
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile StepSums& o) volatile {
    for (int c = 0; c < 4; ++c)
      s[c] += o.s[c];
    sumFn += o.sumFn, contacts += o.contacts, netForce += o.netForce;
  }
};

// Cuda: the work tag of a launch whose REVs live in team scratch level `Level` (0: shared
// memory, 1: global). The level is a compile-time constant of the kernel so that the
// compiler knows the particle arrays' address space: with it a level-0 kernel reads them by
// 32-bit shared-memory loads (LDS) instead of generic 64-bit ones, which also frees
// registers (sm_90, CUDA 13 ptxas: stack frame 512 -> 416 bytes, spill stores 456 -> 196).
//
// FixedSums: the discs' force sums are fixed-point integers (fixedForces, the Cuda default)
// or fp64 atomics; a compile-time choice too, so that the default kernel carries no code of
// the other (measured: 4 convergence instructions per warp and pair from the dead
// compare-and-swap loops, and the branches around them).
template <int Level, bool FixedSums = true> struct InScratchLevel {
  static constexpr int level = Level;
  static constexpr bool fixedSums = FixedSums;
};

// On the CPU backends a team is one thread: plain adds; on Cuda, atomics.
template <class Exec> struct TeamIsOneThread : std::true_type {};
#ifdef KOKKOS_ENABLE_CUDA
template <> struct TeamIsOneThread<Kokkos::Cuda> : std::false_type {};
#endif

// Real: the state (positions, velocities, cell, tangential history, stresses). PairReal:
// the per-pair geometry and kinematics (branch, distance, normal, relative velocity) and
// the force projection; double, or float for the fp32 contact mode (DemControls::
// contactPrecision). Differences of positions are taken in Real before the conversion, and
// the contact law's history update stays in Real: a float f_t would drop the small
// per-step increments k_t du_t of a quasi-static test.
template <class Exec, class Real, class PairReal = Real> struct DemAdvanceKernel {
  using Views = RevBatchViews<typename Exec::memory_space, Real>;
  using Member = typename Kokkos::TeamPolicy<Exec>::member_type;
  using M2 = kernels::Mat2<Real>;
  static constexpr bool kSerialTeam = TeamIsOneThread<Exec>::value;
  static constexpr int kMaxNeighbours = 24; // compile-time cap of the per-particle list

  Views v;
  kernels::CohesiveContactLaw<Real> law;
  int maxParticles;
  int scratchLevel; // Cuda: team scratch level holding the REV's particles (0 if it fits)
  Real damping;
  Real skin;
  Real servoMaxRate; // cap on |dF/dt| of a servo component
  Real unbalancedTol;
  Real stressTolAbs;
  int maxNeighbours;
  int checkEvery;
  int stepsPerLaunch;
  bool pairLoop = false; // threads take listed pairs (false: discs); RevBatch::advance sets it
  bool warpSumsI = true; // Cuda pair loop: i's share summed over a warp's lanes first (set by
                         // RevBatch::advance: on with fp64 atomics, off with fixed point)
  bool warpSumsEarlyStop = false; // ... in as many shuffle rounds as the longest run needs
  int pairCapacity = 0;           // pair loop: the compact pair arrays' length per REV (pairIJ's)
  bool hostSimd = true;           // host: pair forces in vector lanes (false: the scalar disc loop)
  // Host (fp64 or fp32 contacts): the SIMD pass reads the listed pairs from the compact pair arrays
  // of the pair loop (listPairs, storePairs) instead of walking the discs' slots each step; set by
  // RevBatch::advance only where that pass runs.
  bool hostCompactPairs = false;
  // Cuda: the discs' force and torque sums are fixed-point integers (addFixed), so that the
  // contact loop's atomics are native 32-bit integer adds instead of fp64 compare-and-swap
  // loops; forceScale maps a force to its integer units (a power of two, set by
  // RevBatch::advance from the batch's bound on a contact force). A disc's torque word sums
  // the tangential forces f_t of its contacts in those units: every contact turns disc d by
  // +r_d f_t, so its torque is r_d times that sum (discTorque), and one rounded share of f_t
  // serves both discs of a pair.
  bool fixedForces = false;
  Real forceScale = 1;
  // Its inverse, exact (a power of two): the motion update multiplies by it, where a
  // division would cost a software sequence with a slow path per disc and sum (three of
  // them in a profile of the motion update on an H100).
  Real invForceScale = 1;
  // (Cuda: the motion update's displacement check reads float copies of the positions at
  // the last rebuild from team scratch, Local::sxBuild; the fp64 ones stay in global memory,
  // written at each rebuild and saved in checkpoints. A float reduced coordinate is off by
  // at most 2^-25 of the cell, about 6e-7 mean diameters for 400 discs, far inside the
  // check's margin of 0.05 skin. There is no run-time choice of the fp64 ones: a kernel
  // carrying both paths issues the other's address arithmetic, predicated off, for every
  // disc and step, about an eighth of the motion update's instructions.)

  DemAdvanceKernel() = default;
  // The same settings with another pair precision (RevBatch::advance configures one).
  template <class OtherPair>
  explicit DemAdvanceKernel(const DemAdvanceKernel<Exec, Real, OtherPair>& o)
      : v(o.v), law(o.law), maxParticles(o.maxParticles), scratchLevel(o.scratchLevel),
        damping(o.damping), skin(o.skin), servoMaxRate(o.servoMaxRate),
        unbalancedTol(o.unbalancedTol), stressTolAbs(o.stressTolAbs),
        maxNeighbours(o.maxNeighbours), checkEvery(o.checkEvery), stepsPerLaunch(o.stepsPerLaunch),
        pairLoop(o.pairLoop), warpSumsI(o.warpSumsI), warpSumsEarlyStop(o.warpSumsEarlyStop),
        pairCapacity(o.pairCapacity), hostSimd(o.hostSimd), hostCompactPairs(o.hostCompactPairs),
        fixedForces(o.fixedForces), forceScale(o.forceScale), invForceScale(o.invForceScale) {}

  // The particle fields of the REV a team works on. On the host they point straight into
  // the REV's rows of the global Views (one thread, cache-resident); on Cuda they live in
  // team scratch (shared memory when it fits), copied in at the start of a launch and out
  // at its end, so that the per-step traffic and the force atomics stay on chip.
  struct Local {
    // Host: the REV's rows of the global Views, one per field.
    Real *sxRow = nullptr, *syRow = nullptr, *vxRow = nullptr, *vyRow = nullptr,
         *omegaRow = nullptr, *fxRow = nullptr, *fyRow = nullptr, *torqueRow = nullptr,
         *radiusRow = nullptr;
    // Cuda: records in team scratch. Disc i's state at disc[6 i] = (sx, sy, vx, vy, omega,
    // radius), 16-byte aligned: the pair loop reads a disc in three 16-byte loads from one
    // address (immediate offsets) where six 8-byte loads from six arrays took an address
    // computation each (about 25 instructions per warp and 32 pairs for the two discs'
    // loads, and bank conflicts on the partner's six); its force words at
    // force[3 i] = (fx, fy, torque), one address for the three atomics of a share.
    Real* disc = nullptr;
    Real* force = nullptr;
    Real *invMass = nullptr, *invInertia = nullptr;
    float *sxBuild = nullptr, *syBuild = nullptr; // Cuda only
    static constexpr int kDisc = 6, kForce = 3;
    KOKKOS_INLINE_FUNCTION Real& sx(int i) const { return field(sxRow, i, 0); }
    KOKKOS_INLINE_FUNCTION Real& sy(int i) const { return field(syRow, i, 1); }
    KOKKOS_INLINE_FUNCTION Real& vx(int i) const { return field(vxRow, i, 2); }
    KOKKOS_INLINE_FUNCTION Real& vy(int i) const { return field(vyRow, i, 3); }
    KOKKOS_INLINE_FUNCTION Real& omega(int i) const { return field(omegaRow, i, 4); }
    KOKKOS_INLINE_FUNCTION Real& radius(int i) const { return field(radiusRow, i, 5); }
    KOKKOS_INLINE_FUNCTION Real& fx(int i) const { return forceWord(fxRow, i, 0); }
    KOKKOS_INLINE_FUNCTION Real& fy(int i) const { return forceWord(fyRow, i, 1); }
    KOKKOS_INLINE_FUNCTION Real& torque(int i) const { return forceWord(torqueRow, i, 2); }
    // Two neighbouring fields of disc i: (sx, sy), (vx, vy), (omega, radius); one 16-byte
    // shared-memory access each on Cuda.
    struct Two {
      Real a, b;
    };
    KOKKOS_INLINE_FUNCTION Two reduced(int i) const { return two(sxRow, syRow, i, 0); }
    KOKKOS_INLINE_FUNCTION Two velocity(int i) const { return two(vxRow, vyRow, i, 2); }
    KOKKOS_INLINE_FUNCTION Two spinRadius(int i) const { return two(omegaRow, radiusRow, i, 4); }
    KOKKOS_INLINE_FUNCTION void setReduced(int i, Real a, Real b) const {
      setTwo(sxRow, syRow, i, 0, a, b);
    }
    KOKKOS_INLINE_FUNCTION void setVelocity(int i, Real a, Real b) const {
      setTwo(vxRow, vyRow, i, 2, a, b);
    }

  private:
    KOKKOS_INLINE_FUNCTION Real& field(Real* row, int i, int k) const {
      if constexpr (kSerialTeam)
        return (void)k, row[i];
      else
        return (void)row, disc[kDisc * i + k];
    }
    KOKKOS_INLINE_FUNCTION Real& forceWord(Real* row, int i, int k) const {
      if constexpr (kSerialTeam)
        return (void)k, row[i];
      else
        return (void)row, force[kForce * i + k];
    }
    KOKKOS_INLINE_FUNCTION Two two(Real* rowA, Real* rowB, int i, int k) const {
      if constexpr (kSerialTeam) {
        return (void)k, Two{rowA[i], rowB[i]};
      } else {
        (void)rowA, (void)rowB;
#if defined(__CUDA_ARCH__)
        const double2 t = *reinterpret_cast<const double2*>(disc + kDisc * i + k);
        return {t.x, t.y};
#else
        return {disc[kDisc * i + k], disc[kDisc * i + k + 1]};
#endif
      }
    }
    KOKKOS_INLINE_FUNCTION void setTwo(Real* rowA, Real* rowB, int i, int k, Real a, Real b) const {
      if constexpr (kSerialTeam) {
        (void)k, rowA[i] = a, rowB[i] = b;
      } else {
        (void)rowA, (void)rowB;
#if defined(__CUDA_ARCH__)
        *reinterpret_cast<double2*>(disc + kDisc * i + k) = double2{a, b};
#else
        disc[kDisc * i + k] = a, disc[kDisc * i + k + 1] = b;
#endif
      }
    }

  public:
    // Cuda: the REV's loading, H0, dF/dt and the target stress (row-major, 4 each), read
    // every step by every warp: from team scratch a shared-memory load, where the global
    // loads and their address arithmetic stalled each warp's per-step code (ncu).
    Real* loading = nullptr;
  };
  static constexpr int kLoadingValues = 12;
  // (The fp64 positions at the last rebuild, sxBuild and syBuild, stay in global memory:
  // two more arrays of 400 doubles take the REV's scratch past the 40 KB that Kokkos 3.4
  // gives a Cuda team in shared memory, and the whole REV then runs from global scratch,
  // 1.7x slower: measured on an H100, docs/performance.md. As floats they fit.)
  static constexpr int kLocalArrays = 11;
  // The particle arrays, the float build positions, the loading (Local::loading), the two
  // step cells and the cell owner's state (StepCell), then the team's step flags
  // (kFlagRebuild, kFlagRunaway, kFlagPairs) in the last 64 bytes.
  KOKKOS_INLINE_FUNCTION static std::size_t arrayBytes(int maxParticles) {
    const std::size_t n = static_cast<std::size_t>(maxParticles);
    return kLocalArrays * n * sizeof(Real) + 2 * n * sizeof(float) + kLoadingValues * sizeof(Real) +
           kCellBytes;
  }
  // (+ 16: room for get_shmem_aligned to align the disc records to 16 bytes)
  KOKKOS_INLINE_FUNCTION static std::size_t scratchBytes(int maxParticles) {
    return arrayBytes(maxParticles) + 64 + 16;
  }
  // Written by any thread during the motion update, read by all after the next barrier:
  // [0] the neighbour list must be rebuilt, [1] a disc ran away (the run stops); [2] the
  // number of listed pairs held in the compact pair arrays (pair loop), written by
  // listPairs; over pairCapacity when they could not hold them all.
  static constexpr int kFlagRebuild = 0, kFlagRunaway = 1, kFlagPairs = 2;
  KOKKOS_INLINE_FUNCTION int slot(int i, int k) const {
    return Views::slotIndex(i, k, maxParticles, maxNeighbours);
  }

  template <class T> KOKKOS_INLINE_FUNCTION static void add(T& dst, T val) {
    if constexpr (kSerialTeam) {
      dst += val;
    } else {
      Kokkos::atomic_add(&dst, val);
    }
  }

  // Fixed-point sums of the discs' forces and torques (Cuda, fixedForces). A share x =
  // round(value * scale), |x| < 2^48 by the choice of scale, is split as x = hi * 2^24 + lo
  // (kernels/FixedPointSum.hpp, whose arithmetic the host tests check), and hi and lo are
  // added by two native 32-bit integer atomics into the two halves of the disc's 64-bit
  // word; the word's value is hi_sum * 2^24 + lo_sum, exact and independent of the order of
  // the adds. Resolution: 2^-48 of the bound on one contact's force (RevBatch::advance). In
  // global scratch (Level 1, the launch's work tag) the word is the plain 64-bit sum
  // instead (fixedValue reads either).
  template <class Tag>
  KOKKOS_INLINE_FUNCTION void addFixed(Real& word, Real value, Real scale) const {
#if defined(__CUDA_ARCH__)
    if constexpr (Tag::level == 0) {
      // = splitFixed(__double2ll_rn(value * scale)), tests/dem/test_fixed_point_sum.cpp
      addSplit(word, kernels::splitRoundedByShift(value * scale));
    } else { // global scratch (REVs too large for shared memory): the plain 64-bit integer,
             // whose atomic add is native in global memory
      const long long x = kernels::roundToInt64ByShift(value * scale); // (= __double2ll_rn's)
      atomicAdd(reinterpret_cast<unsigned long long*>(&word), static_cast<unsigned long long>(x));
    }
#else
    (void)word, (void)value, (void)scale;
#endif
  }
#if defined(__CUDA_ARCH__)
  // A split share into a shared-memory word: two native 32-bit atomic adds.
  KOKKOS_INLINE_FUNCTION static void addSplit(Real& word, kernels::FixedSplit part) {
    const unsigned a = static_cast<unsigned>(__cvta_generic_to_shared(&word));
    asm volatile("red.shared.add.u32 [%0], %1;" ::"r"(a), "r"(part.lo) : "memory");
    asm volatile("red.shared.add.u32 [%0], %1;" ::"r"(a + 4u), "r"(part.hi) : "memory");
  }
#endif
  // Pair loop, fixed-point sums: a touching pair's shares, force (fjx, fjy) on j and its
  // opposite on i, and the tangential force ft on both (their torque words). Three
  // roundings instead of six: i's share is the exact negative of j's integer (round half to
  // even is odd-symmetric, so it is also round(-f * scale)), taken from j's split by
  // negatedSplit; the torque words sum f_t itself (forceScale's comment).
  template <class Tag>
  KOKKOS_INLINE_FUNCTION void addPairFixed(const Local& p, int i, int j, Real fjx, Real fjy,
                                           Real ft) const {
#if defined(__CUDA_ARCH__)
    if constexpr (Tag::level == 0) {
      const kernels::FixedSplit x = kernels::splitRoundedByShift(fjx * forceScale);
      const kernels::FixedSplit y = kernels::splitRoundedByShift(fjy * forceScale);
      const kernels::FixedSplit t = kernels::splitRoundedByShift(ft * forceScale);
      addSplit(p.fx(j), x), addSplit(p.fy(j), y), addSplit(p.torque(j), t);
      addSplit(p.fx(i), kernels::negatedSplit(x)), addSplit(p.fy(i), kernels::negatedSplit(y));
      addSplit(p.torque(i), t);
    } else { // global scratch: plain 64-bit integers (addFixed)
      using U = unsigned long long;
      const long long x = kernels::roundToInt64ByShift(fjx * forceScale);
      const long long y = kernels::roundToInt64ByShift(fjy * forceScale);
      const long long t = kernels::roundToInt64ByShift(ft * forceScale);
      atomicAdd(reinterpret_cast<U*>(&p.fx(j)), static_cast<U>(x));
      atomicAdd(reinterpret_cast<U*>(&p.fy(j)), static_cast<U>(y));
      atomicAdd(reinterpret_cast<U*>(&p.torque(j)), static_cast<U>(t));
      atomicAdd(reinterpret_cast<U*>(&p.fx(i)), static_cast<U>(-x));
      atomicAdd(reinterpret_cast<U*>(&p.fy(i)), static_cast<U>(-y));
      atomicAdd(reinterpret_cast<U*>(&p.torque(i)), static_cast<U>(t));
    }
#else
    (void)p, (void)i, (void)j, (void)fjx, (void)fjy, (void)ft;
#endif
  }
  // The value of a word that addFixed summed into, in force (or torque) units: times the
  // inverse of the scale (a power of two, so the product is the exact quotient).
  template <class Tag> KOKKOS_INLINE_FUNCTION Real fixedValue(Real word, Real invScale) const {
#if defined(__CUDA_ARCH__)
    const long long whole = __double_as_longlong(word);
    if constexpr (Tag::level != 0)
      return static_cast<Real>(whole) * invScale;
    else
      return static_cast<Real>(kernels::joinFixed(static_cast<std::uint64_t>(whole))) * invScale;
#else
    (void)invScale;
    return word;
#endif
  }
  // What disc d's torque word sums for a contact of tangential force ft: r_d ft, or with
  // the fixed-point sums ft itself (forceScale's comment).
  template <class Tag> KOKKOS_INLINE_FUNCTION static Real torqueShare(Real rd, Real ft) {
    if constexpr (!kSerialTeam && Tag::fixedSums)
      return (void)rd, ft;
    else
      return rd * ft;
  }
  // Disc d's share of a contact: force (fx, fy) and tq (torqueShare) into its torque word.
  template <class Tag>
  KOKKOS_INLINE_FUNCTION void addToDisc(const Local& p, int d, Real fx, Real fy, Real tq) const {
    if constexpr (!kSerialTeam && Tag::fixedSums) {
      addFixed<Tag>(p.fx(d), fx, forceScale);
      addFixed<Tag>(p.fy(d), fy, forceScale);
      addFixed<Tag>(p.torque(d), tq, forceScale);
      return;
    }
    add(p.fx(d), fx);
    add(p.fy(d), fy);
    add(p.torque(d), tq);
  }
  template <class Tag> KOKKOS_INLINE_FUNCTION Real discForce(Real word) const {
    if constexpr (!kSerialTeam && Tag::fixedSums)
      return fixedValue<Tag>(word, invForceScale);
    else
      return word;
  }
  // The torque of disc d (radius rd) from its torque word.
  template <class Tag> KOKKOS_INLINE_FUNCTION Real discTorque(Real word, Real rd) const {
    if constexpr (!kSerialTeam && Tag::fixedSums)
      return rd * fixedValue<Tag>(word, invForceScale);
    else
      return (void)rd, word;
  }

  // Pair loop: disc i's share (fx, fy, torque) of pair q. On Cuda the lanes of a warp hold
  // consecutive pairs (Kokkos 3.4's TeamThreadRange gives thread t the items t, t + team
  // size, ...; one thread per team row), and pairs are sorted by i, so about 3.5 adjacent
  // lanes share one i: their shares are summed by shuffles (a segmented sum, 5 rounds), and
  // only the first lane of each run of equal i adds it to the disc. An fp64 atomic add into
  // shared memory is a compare-and-swap loop on sm_90, and lanes that hit the same address
  // retry one after another (docs/performance.md); so the warp sums run with fp64 atomics
  // (warpSumsI), and with the fixed-point sums' native integer atomics every pair adds its
  // share itself, which is faster there. `items` is the loop's length: the lanes
  // past it in the last pass take no part. An open pair (touching false) joins the warp sum
  // with a zero share; without the warp sum it adds nothing.
  template <class Tag>
  KOKKOS_INLINE_FUNCTION void addShareOfI(const Local& p, int i, Real fx, Real fy, Real tq,
                                          bool touching, int q, int items) const {
#if defined(__CUDA_ARCH__)
    if constexpr (!kSerialTeam) {
      if (warpSumsI) {
        const int lane = static_cast<int>((threadIdx.x + blockDim.x * threadIdx.y) & 31u);
        const int lanes = items - (q - lane) < 32 ? items - (q - lane) : 32;
        const unsigned mask = lanes == 32 ? 0xFFFFFFFFu : (1u << lanes) - 1u;
        // warpSumsEarlyStop: the rounds stop once no lane has a partner of the same i at the
        // offset; every run is then shorter than it, so its first lane holds the whole sum
        // (runs are 3.5 pairs long on average: 2 or 3 rounds instead of 5).
        for (int offset = 1; offset < 32; offset <<= 1) {
          const int iOther = __shfl_down_sync(mask, i, offset);
          const bool same = lane + offset < lanes && iOther == i;
          if (warpSumsEarlyStop && !__any_sync(mask, same)) break;
          const Real fxOther = __shfl_down_sync(mask, fx, offset);
          const Real fyOther = __shfl_down_sync(mask, fy, offset);
          const Real tqOther = __shfl_down_sync(mask, tq, offset);
          if (same) fx += fxOther, fy += fyOther, tq += tqOther;
        }
        const int iBefore = __shfl_up_sync(mask, i, 1);
        if (lane == 0 || iBefore != i) addToDisc<Tag>(p, i, fx, fy, tq);
        return;
      }
    }
#endif
    (void)q, (void)items;
    if (!touching) return;
    addToDisc<Tag>(p, i, fx, fy, tq);
  }

  KOKKOS_INLINE_FUNCTION M2 load(const typename Views::template PerItem<Real>& a, int rev) const {
    return {a(rev, 0), a(rev, 1), a(rev, 2), a(rev, 3)};
  }
  KOKKOS_INLINE_FUNCTION static void store(const typename Views::template PerItem<Real>& a, int rev,
                                           const M2& m) {
    a(rev, 0) = m.xx, a(rev, 1) = m.xy, a(rev, 2) = m.yx, a(rev, 3) = m.yy;
  }

  // The largest distance at which the REV's pairs are listed: two of its largest radii and
  // the skin (the cell list's bin width; with the cell's deformation, what the rebuild
  // criterion scales).
  KOKKOS_INLINE_FUNCTION Real largestReach(int rev) const {
    return 2 * v.maxRadius(rev) + skin;
  }

  // Cell list in reduced coordinates, then each particle's half list (j > i) with the
  // history of pairs that were already listed carried over (docs/design.md, "The REV and its
  // contact law": f_t and the cohesion flag survive rebuilds).
  KOKKOS_INLINE_FUNCTION void rebuild(const Member& team, int rev, int n, const M2& H,
                                      const Local& p) const {
    using Kokkos::Experimental::sqrt;
    Real w1, w2;
    kernels::perpendicularWidths(H, w1, w2);
    const Real rc = largestReach(rev);
    if (rc > Real(0.5) * (w1 < w2 ? w1 : w2)) {
      Kokkos::single(Kokkos::PerTeam(team), [&]() { v.errorFlags(rev) |= kCellTooSmall; });
      team.team_barrier(); // every thread has read the rebuild flag before it is reset
      return;
    }
    int nb1 = static_cast<int>(w1 / rc), nb2 = static_cast<int>(w2 / rc);
    if (nb1 < 3) nb1 = 1;
    if (nb2 < 3) nb2 = 1;
    while (nb1 * nb2 > static_cast<int>(v.binCount.extent(1))) {
      if (nb1 >= nb2)
        nb1 = nb1 - 1 < 3 ? 1 : nb1 - 1;
      else
        nb2 = nb2 - 1 < 3 ? 1 : nb2 - 1;
    }
    const int nbins = nb1 * nb2;
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, nbins),
                         [&](int b) { v.binCount(rev, b) = 0; });
    team.team_barrier();
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
      int b1 = static_cast<int>(p.sx(i) * nb1), b2 = static_cast<int>(p.sy(i) * nb2);
      b1 = b1 >= nb1 ? nb1 - 1 : b1;
      b2 = b2 >= nb2 ? nb2 - 1 : b2;
      const int b = b1 + nb1 * b2;
      v.binOf(rev, i) = b;
      add(v.binCount(rev, b), 1);
    });
    team.team_barrier();
    Kokkos::single(Kokkos::PerTeam(team), [&]() {
      int run = 0;
      for (int b = 0; b < nbins; ++b) {
        v.binStart(rev, b) = run;
        run += v.binCount(rev, b);
        v.binCount(rev, b) = 0;
      }
    });
    team.team_barrier();
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
      const int b = v.binOf(rev, i);
      int slot;
      if constexpr (kSerialTeam) {
        slot = v.binCount(rev, b)++;
      } else {
        slot = Kokkos::atomic_fetch_add(&v.binCount(rev, b), 1);
      }
      v.binList(rev, v.binStart(rev, b) + slot) = i;
    });
    team.team_barrier();
    if constexpr (!kSerialTeam) {
      // Each bin's discs in ascending order, as one thread lists them: the neighbour lists,
      // and so the pairs' order and every sum over them, do not depend on the order in
      // which the atomics above ran (with fixed-point forces a Cuda run repeats bitwise).
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, nbins), [&](int b) {
        const int start = v.binStart(rev, b), end = start + v.binCount(rev, b);
        for (int q = start + 1; q < end; ++q) {
          const int d = v.binList(rev, q);
          int r = q - 1;
          for (; r >= start && v.binList(rev, r) > d; --r)
            v.binList(rev, r + 1) = v.binList(rev, r);
          v.binList(rev, r + 1) = d;
        }
      });
      team.team_barrier();
    }
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
      int oldJ[kMaxNeighbours];
      Real oldFt[kMaxNeighbours];
      std::uint8_t oldFlag[kMaxNeighbours];
      const int oldCount = v.nbCount(rev, i);
      for (int k = 0; k < oldCount; ++k) {
        oldJ[k] = v.nbJ(rev, slot(i, k));
        oldFt[k] = v.nbFt(rev, slot(i, k));
        oldFlag[k] = v.nbFlag(rev, slot(i, k));
      }
      const Real si = p.sx(i), ti = p.sy(i), ri = p.radius(i);
      const int b = v.binOf(rev, i), b1 = b % nb1, b2 = b / nb1;
      const int lo1 = nb1 == 1 ? 0 : -1, hi1 = nb1 == 1 ? 0 : 1;
      const int lo2 = nb2 == 1 ? 0 : -1, hi2 = nb2 == 1 ? 0 : 1;
      int count = 0;
      bool overflow = false;
      for (int d2 = lo2; d2 <= hi2; ++d2) {
        const int c2 = (b2 + d2 + nb2) % nb2;
        for (int d1 = lo1; d1 <= hi1; ++d1) {
          const int c = (b1 + d1 + nb1) % nb1 + nb1 * c2;
          const int start = v.binStart(rev, c), end = start + v.binCount(rev, c);
          for (int q = start; q < end; ++q) {
            const int j = v.binList(rev, q);
            if (j <= i) continue;
            const Real dsx = kernels::minimumImage(p.sx(j) - si);
            const Real dsy = kernels::minimumImage(p.sy(j) - ti);
            Real lx, ly;
            H.apply(dsx, dsy, lx, ly);
            const Real reach = ri + p.radius(j) + skin;
            if (lx * lx + ly * ly >= reach * reach) continue;
            if (count >= maxNeighbours) {
              overflow = true;
              continue;
            }
            Real ft = 0;
            std::uint8_t flag = 0;
            for (int k = 0; k < oldCount; ++k)
              if (oldJ[k] == j) {
                ft = oldFt[k];
                flag = oldFlag[k];
                break;
              }
            v.nbJ(rev, slot(i, count)) = j;
            v.nbFt(rev, slot(i, count)) = ft;
            v.nbFlag(rev, slot(i, count)) = flag;
            ++count;
          }
        }
      }
      v.nbCount(rev, i) = count;
      v.sxBuild(rev, i) = si;
      v.syBuild(rev, i) = ti;
      if constexpr (!kSerialTeam)
        p.sxBuild[i] = static_cast<float>(si), p.syBuild[i] = static_cast<float>(ti);
      if (overflow) v.errorFlags(rev) |= kNeighbourOverflow; // benign race: same value
    });
    team.team_barrier();
  }

  // One listed pair (i, j > i) in the current cell (H, Hdot as PairReal) with its history
  // (ftHist, flagHist: in its slot, or in the compact pair arrays during a pair loop):
  // updates the history and returns whether the pair touches, with the force on j (fjx,
  // fjy), the tangential force ft (torque r ft on both), the normal force and the branch
  // l = x_j - x_i.
  using P = PairReal;
  using P2 = kernels::Mat2<P>;
  KOKKOS_INLINE_FUNCTION static P2 pairMatrix(const M2& m) {
    return {P(m.xx), P(m.xy), P(m.yx), P(m.yy)};
  }
  struct PairForce {
    Real fjx, fjy, ft, fn, lx, ly;
  };
  // A touching pair's share of the step sums: f (x) l (eq. 2), |f_n| and the count.
  KOKKOS_INLINE_FUNCTION static void addToSums(const PairForce& f, StepSums<Real>& acc) {
    acc.s[0] += f.fjx * f.lx, acc.s[1] += f.fjx * f.ly;
    acc.s[2] += f.fjy * f.lx, acc.s[3] += f.fjy * f.ly;
    acc.sumFn += Kokkos::Experimental::fabs(f.fn);
    acc.contacts += 1;
  }
#if defined(__CUDA_ARCH__)
  // 1/sqrt(x) of a pair's squared distance x: the hardware's approximation (MUFU.RSQ64H) and
  // one third-order Newton step y (1 + e/2 + 3e^2/8), e = 1 - x y^2, i.e. the fast path of
  // CUDA's rsqrt(double), the same instructions and bits, without its test for a zero,
  // subnormal, infinite or NaN x and the branch to the slow path (5 instructions per pair;
  // the SASS of a test kernel, CUDA 13 PTX and 11.8's ptxas). A pair within reach has x of
  // order of the squared radii; x = 0 (two discs at one place) gives NaN here, where the
  // slow path's infinity gave a NaN normal: the run stops as diverged either way.
  KOKKOS_INLINE_FUNCTION static double pairRsqrt(double x) {
    double y;
    asm("rsqrt.approx.ftz.f64 %0, %1;" : "=d"(y) : "d"(x));
    const double e = fma(-x, y * y, 1.0);
    return fma(fma(0.375, e, 0.5), y * e, y);
  }
  KOKKOS_INLINE_FUNCTION static float pairRsqrt(float x) {
    return rsqrtf(x);
  }
#endif
  KOKKOS_INLINE_FUNCTION bool pairForce(int i, int j, Real& ftHist, std::uint8_t& flagHist,
                                        const P2& H, const P2& Hdot, Real dt, const Local& p,
                                        PairForce& out) const {
    using Kokkos::Experimental::sqrt;
    const auto si = p.reduced(i), sj = p.reduced(j);
    const auto wi = p.spinRadius(i), wj = p.spinRadius(j); // (omega, radius)
    const P dsx = P(kernels::minimumImage(sj.a - si.a));
    const P dsy = P(kernels::minimumImage(sj.b - si.b));
    P lx, ly;
    H.apply(dsx, dsy, lx, ly);
    const P ri = P(wi.b), rj = P(wj.b);
    const P d2 = lx * lx + ly * ly, reach = ri + rj;
    if (d2 > reach * reach) { // open: history and cohesion lost for good
      if (flagHist != 0 || ftHist != Real(0)) {
        ftHist = 0;
        flagHist = 0;
      }
      return false;
    }
    P d, nx, ny;
#if defined(__CUDA_ARCH__)
    // Cuda: the normal from one reciprocal square root (d = d2 / sqrt(d2), n = l / sqrt(d2))
    // instead of a square root and two divisions, software sequences in fp64 there. Not a
    // run-time choice: a kernel carrying both sequences pays for both in registers
    // (docs/performance.md).
    const P inv = pairRsqrt(d2);
    d = d2 * inv, nx = lx * inv, ny = ly * inv;
#else
    d = sqrt(d2);
    nx = lx / d, ny = ly / d;
#endif
    const P delta = d - reach, tx = -ny, ty = nx;
    // Relative velocity of j's contact point w.r.t. i's: fluctuations, the affine field
    // Hdot ds across the branch, and the spins (omega x r).
    P ax, ay;
    Hdot.apply(dsx, dsy, ax, ay);
    const auto vi = p.velocity(i), vj = p.velocity(j);
    const P rvx = P(vj.a - vi.a) + ax, rvy = P(vj.b - vi.b) + ay;
    const P vt = rvx * tx + rvy * ty - P(wi.a) * ri - P(wj.a) * rj;
    const auto res = law(Real(delta), Real(vt) * dt, ftHist, (flagHist & 1) != 0);
    ftHist = res.ft;
    const std::uint8_t flag = res.cohesive ? 1 : 0;
    if (flag != flagHist) flagHist = flag; // (a byte store per pair and step saved)
    // Force on j: +fn n - ft t; on i the opposite. Torque on both: +r ft.
    const P fn = P(res.fn), ft = P(res.ft);
    out = {Real(fn * nx - ft * tx), Real(fn * ny - ft * ty), res.ft, res.fn, Real(lx), Real(ly)};
    return true;
  }

  // Whether the compact pair arrays hold the REV's listed pairs during a launch (listed at
  // its start and after each rebuild, stored back into the slots before a rebuild and at
  // its end): for the pair loop, and on the host for the SIMD pass (hostCompactPairs).
  KOKKOS_INLINE_FUNCTION bool pairArrays() const {
    if constexpr (kSerialTeam)
      return pairLoop || hostCompactPairs;
    else
      return pairLoop;
  }
  // Pair loop: the listed pairs of the REV, compact in disc order (a team scan of the
  // counts), with their history copied out of the slots, so that each step reads one
  // packed (i, j) and the history of pair q at index q (coalesced over a warp) instead of
  // three scattered slot loads; their number into flags[kFlagPairs]. A REV that lists more
  // pairs than the arrays hold (pairCapacity) runs the disc loop on its slots until the
  // next rebuild: slower, the same physics.
  KOKKOS_INLINE_FUNCTION void listPairs(const Member& team, int rev, int n, int* flags) const {
    Kokkos::parallel_scan(Kokkos::TeamThreadRange(team, n), [&](int i, int& start, bool final) {
      const int count = v.nbCount(rev, i);
      if (final) {
        if (start + count <= pairCapacity)
          for (int k = 0; k < count; ++k) {
            const int sk = slot(i, k), q = start + k;
            v.pairIJ(rev, q) = static_cast<std::uint32_t>(i) |
                               (static_cast<std::uint32_t>(v.nbJ(rev, sk)) << 16) |
                               (static_cast<std::uint32_t>(v.nbFlag(rev, sk) & 1) << 31);
            v.pairK(rev, q) = static_cast<std::uint8_t>(k);
            v.pairFt(rev, q) = v.nbFt(rev, sk);
          }
        if (i == n - 1) flags[kFlagPairs] = start + count;
      }
      start += count;
    });
    team.team_barrier();
  }
  // The compact pairs' history back into the slots (before a rebuild, which carries it
  // over from the slots, and at the launch end); then none is held.
  KOKKOS_INLINE_FUNCTION void storePairs(const Member& team, int rev, int* flags) const {
    const int count = flags[kFlagPairs];
    if (count > pairCapacity) return; // the disc loop ran on the slots
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, count), [&](int q) {
      const std::uint32_t ij = v.pairIJ(rev, q);
      const int sk = slot(static_cast<int>(ij & 0xFFFFu), v.pairK(rev, q));
      v.nbFt(rev, sk) = v.pairFt(rev, q);
      v.nbFlag(rev, sk) = static_cast<std::uint8_t>(ij >> 31);
    });
    team.team_barrier();
    Kokkos::single(Kokkos::PerTeam(team), [&]() { flags[kFlagPairs] = 0; });
    team.team_barrier();
  }

#if FEMXDEM_HOST_SIMD
  // Host: the REV's listed pairs in blocks, their forces in vector lanes
  // (kernels/PairForcesSimd.hpp), then a scalar scatter that adds them to the discs and to
  // the sums in the order of discForces, so the two give the same bits. The pairs come from
  // the compact pair arrays when they hold the REV's (compactCount of them, listPairs'
  // order: disc i ascending, then i's slots, the disc loop's order), else from a walk over
  // the discs' slots (compactCount < 0). The compact arrays make the block's inputs one
  // linear copy and its history one linear store (perf record, docs/performance.md: the
  // walk, the scatter and the history stores held 28.5 % of the step, the vector pass 35 %;
  // with the compact arrays and the scatter's sums in locals, 19 % and 44 %).
  void hostForces(int rev, int n, int compactCount, const M2& H, const M2& Hdot, Real dt,
                  const Local& p, bool measure, StepSums<Real>& acc) const {
    using Block = kernels::PairBlock<Real, 64>;
    constexpr int W = kernels::pairBlockLanes<Real, PairReal>();
    Block b;
    // fp32 contacts: the float copies of the pass's stages (kernels/PairForcesSimd.hpp).
    using Scratch = std::conditional_t<std::is_same<PairReal, Real>::value, char,
                                       kernels::PairScratchFloat<Block::kSize>>;
    Scratch floats;
    int sk[Block::kSize];
    // The discs as records (kernels::packDiscRecords), in a buffer of the calling thread
    // that grows to the largest REV it meets.
    thread_local std::vector<Real> records;
    const std::size_t need = static_cast<std::size_t>(kernels::kDiscRecord) * n + 8;
    if (records.size() < need) records.resize(need);
    Real* const rec = reinterpret_cast<Real*>(
        (reinterpret_cast<std::uintptr_t>(records.data()) + 63) & ~std::uintptr_t(63));
    kernels::packDiscRecords(
        kernels::DiscArrays<Real>{p.sxRow, p.syRow, p.vxRow, p.vyRow, p.omegaRow, p.radiusRow}, n,
        rec);
    // The REV's rows of the neighbour slots and of the compact pair arrays (host: one REV's
    // items are contiguous).
    Real* ftRow = &v.nbFt(rev, 0);
    std::uint8_t* flagRow = &v.nbFlag(rev, 0);
    std::uint32_t* ijPairs = compactCount >= 0 ? &v.pairIJ(rev, 0) : nullptr;
    Real* ftPairs = compactCount >= 0 ? &v.pairFt(rev, 0) : nullptr;
    int owner = -1; // the disc whose own sums fxi, fyi, tqi are open, across blocks
    Real fxi = 0, fyi = 0, tqi = 0;
    // The last open disc's sums, once every block has passed.
    const auto flush = [&]() {
      if (owner >= 0) p.fx(owner) += fxi, p.fy(owner) += fyi, p.torque(owner) += tqi;
    };
    // The block's pairs [0, count); from the compact arrays, starting at pair `first`.
    const auto scatter = [&](int count, int first) {
      int padded = (count + W - 1) / W * W;
      for (int q = count; q < padded; ++q) // a repeated real pair, its result unused
        b.i[q] = b.i[count - 1], b.j[q] = b.j[count - 1], b.ftPrev[q] = b.ftPrev[count - 1],
        b.cohesivePrev[q] = b.cohesivePrev[count - 1];
      if constexpr (std::is_same<PairReal, Real>::value)
        kernels::pairForcesSimd(b, padded, rec, H, Hdot, dt, law);
      else
        kernels::pairForcesSimd(b, floats, padded, rec, H, Hdot, dt, law);
      // The history of every listed pair (an open pair's is reset to zero): in the compact
      // arrays by one linear loop, in the slots as the scatter passes them.
      if (ijPairs)
        for (int q = 0; q < count; ++q) {
          const std::uint32_t flag = b.cohesive[q] != Real(0) ? 1u : 0u;
          ftPairs[first + q] = b.ft[q];
          ijPairs[first + q] = (ijPairs[first + q] & 0x7FFFFFFFu) | (flag << 31);
        }
      // The open disc's sums in locals through the block: the lambdas' captures by
      // reference kept them in memory, a store and a reload per pair (perf annotate).
      // So are the disc rows and the measure flag, which it reloaded after each force store.
      int own = owner;
      Real sx = fxi, sy = fyi, st = tqi;
      Real *const fx = p.fxRow, *const fy = p.fyRow, *const tq = p.torqueRow;
      const Real* const radius = p.radiusRow;
      const bool sums = measure;
      for (int q = 0; q < count; ++q) {
        const int i = static_cast<int>(b.i[q]), j = static_cast<int>(b.j[q]);
        if (i != own) {
          if (own >= 0) fx[own] += sx, fy[own] += sy, tq[own] += st;
          sx = sy = st = 0, own = i;
        }
        if (!ijPairs) {
          ftRow[sk[q]] = b.ft[q];
          flagRow[sk[q]] = b.cohesive[q] != Real(0) ? 1 : 0;
        }
        if (b.active[q] == Real(0)) continue;
        const Real fjx = b.fjx[q], fjy = b.fjy[q], ft = b.ft[q];
        sx -= fjx, sy -= fjy, st += radius[i] * ft;
        fx[j] += fjx, fy[j] += fjy, tq[j] += radius[j] * ft;
        if (sums) addToSums({fjx, fjy, ft, b.fn[q], b.lx[q], b.ly[q]}, acc);
      }
      owner = own, fxi = sx, fyi = sy, tqi = st;
    };
    if (ijPairs) {
      for (int first = 0; first < compactCount; first += Block::kSize) {
        const int count = compactCount - first < Block::kSize ? compactCount - first : Block::kSize;
        for (int q = 0; q < count; ++q) { // (the pair word: i | j << 16 | cohesive << 31)
          const std::uint32_t ij = ijPairs[first + q];
          b.i[q] = ij & 0xFFFFu, b.j[q] = (ij >> 16) & 0x7FFFu;
          b.ftPrev[q] = ftPairs[first + q], b.cohesivePrev[q] = Real(ij >> 31);
        }
        scatter(count, first);
      }
      flush();
      return;
    }
    int count = 0;
    const int* countRow = &v.nbCount(rev, 0);
    const int* jRow = &v.nbJ(rev, 0);
    for (int i = 0; i < n; ++i) {
      const int listed = countRow[i];
      for (int k = 0; k < listed; ++k) {
        const int s = slot(i, k);
        b.i[count] = i, b.j[count] = jRow[s], sk[count] = s;
        b.ftPrev[count] = ftRow[s], b.cohesivePrev[count] = (flagRow[s] & 1) ? 1 : 0;
        if (++count == Block::kSize) scatter(count, 0), count = 0;
      }
    }
    if (count > 0) scatter(count, 0);
    flush();
  }
#endif

  // The host backends (a team is one thread; no team scratch).
  KOKKOS_INLINE_FUNCTION void operator()(const Member& team) const {
    run<InScratchLevel<0, false>>(team);
  }
  // Cuda: the launch's scratch level and force sums as a work tag (RevBatch::advance sets
  // scratchLevel and fixedForces to the same).
  template <int Level, bool FixedSums>
  KOKKOS_INLINE_FUNCTION void operator()(InScratchLevel<Level, FixedSums>,
                                         const Member& team) const {
    run<InScratchLevel<Level, FixedSums>>(team);
  }

  // The cell of one step, as the team's cell owner computes it (updateCell): F, the cell H
  // = F H0 with its inverse and rate Hdot = dF/dt H0, how far the cell has deformed since
  // the last rebuild (cellShift, |H HBuild^-1 - I| times the largest reach), and the
  // loading's phase, steps left and check phase after the step's update. On Cuda two of
  // them in team scratch, by step parity: the owner, one thread, writes step n + 1's during
  // step n's motion update (after the contact sums, which its servo needs) while the other
  // threads read step n's. Done by every thread of the team, this arithmetic is 12 % of
  // the kernel's instructions (each of a team's four warps 270 a step) and holds F, the
  // stress and the rebuild cell in registers across the contact loop. Two buffers and the
  // barriers a step has already: no barrier is added.
  struct StepCell {
    Real F[4], H[4], Hinv[4], Hdot[4];
    Real cellShift;
    std::int64_t stepsLeft;
    int phase, checkPhase;
  };
  // The owner's state across steps, read by the team after the step's last barrier: the
  // stress of the last measured step (eq. 2; the servo's input, the divergence and
  // equilibrium checks, what the REV reports) and the inverse of the cell at the last rebuild.
  struct CellOwnerState {
    Real sigma[4], HBuildInv[4];
  };
  static constexpr std::size_t kCellBytes = 2 * sizeof(StepCell) + sizeof(CellOwnerState);
  KOKKOS_INLINE_FUNCTION static M2 cellMatrix(const Real* m) {
    return {m[0], m[1], m[2], m[3]};
  }
  KOKKOS_INLINE_FUNCTION static void setCellMatrix(Real* dst, const M2& m) {
    dst[0] = m.xx, dst[1] = m.xy, dst[2] = m.yx, dst[3] = m.yy;
  }
  // The owner: the cell of a step (`next`) from the previous step's F, phase and steps left
  // (at a launch's start the REV's saved ones), the step's check phase and the owner's
  // state. Imposed rate on strain-controlled components while deforming, a first-order
  // servo on stress-controlled ones (compression positive: too little compression, sigma <
  // target, shrinks the cell).
  KOKKOS_INLINE_FUNCTION void updateCell(StepCell& next, const M2& Fprev, int phase,
                                         std::int64_t stepsLeft, int checkPhase,
                                         const CellOwnerState& own, const Local& p, int rev,
                                         Real dt, Real servoGain, int mask, bool relax) const {
    // The REV's loading is read from memory at each update rather than kept in registers
    // (on Cuda from team scratch).
    M2 H0, rate, target;
    if constexpr (kSerialTeam) {
      (void)p;
      H0 = load(v.cellH0, rev), rate = load(v.rateF, rev), target = load(v.targetStress, rev);
    } else {
      const Real* u = p.loading;
      H0 = {u[0], u[1], u[2], u[3]}, rate = {u[4], u[5], u[6], u[7]};
      target = {u[8], u[9], u[10], u[11]};
    }
    M2 Fdot;
    for (int c = 0; c < 4; ++c) {
      if (mask & (1 << c)) {
        // Stress-controlled: the servo's correction (capped) on top of the component's
        // feed-forward rate (RevLoading::dF over the phase; 0: a proportional servo).
        Real r = servoGain * (own.sigma[c] - target[c]);
        r = r > servoMaxRate ? servoMaxRate : (r < -servoMaxRate ? -servoMaxRate : r);
        Fdot[c] = rate[c] + r;
      } else {
        Fdot[c] = phase == 1 ? rate[c] : Real(0);
      }
    }
    M2 F = Fprev + Fdot * dt;
    if (phase == 1 && --stepsLeft <= 0) {
      for (int c = 0; c < 4; ++c)
        if (!(mask & (1 << c))) F[c] = v.targetF(rev, c); // land exactly on the target
      phase = relax ? 2 : 0; // without relaxation: idle after this step (constant-rate runs)
    }
    const M2 H = F * H0;
    // Neighbour list: rebuilt when a particle moved more than the skin allows, or when the
    // cell deformed enough to change pair distances by that much (run).
    const Real reachMax = largestReach(rev);
    next.cellShift = (H * cellMatrix(own.HBuildInv) - M2::identity()).frobenius() * reachMax;
    setCellMatrix(next.F, F), setCellMatrix(next.H, H), setCellMatrix(next.Hinv, H.inverse());
    setCellMatrix(next.Hdot, Fdot * H0);
    next.stepsLeft = stepsLeft, next.phase = phase, next.checkPhase = checkPhase;
  }

  template <class Tag> KOKKOS_INLINE_FUNCTION void run(const Member& team) const {
    using Kokkos::Experimental::fabs;
    using Kokkos::Experimental::sqrt;
    const int rev = team.league_rank();
    if (v.phase(rev) <= 0 || v.errorFlags(rev) != 0) return; // at equilibrium or halted
    const int n = v.numParticles(rev);
    const Real dt = v.timeStep(rev);
    const int mask = v.stressMask(rev);
    Real unbalanced = v.unbalanced(rev);
    int errors = 0;

    Local p;
    int hostFlags[3] = {0, 0, 0};
    int* flags = hostFlags;
    StepCell hostCells[2];
    CellOwnerState hostOwner;
    StepCell* cells = hostCells;
    CellOwnerState* own = &hostOwner;
    if constexpr (kSerialTeam) {
      p.sxRow = &v.sx(rev, 0), p.syRow = &v.sy(rev, 0), p.vxRow = &v.vx(rev, 0);
      p.vyRow = &v.vy(rev, 0), p.omegaRow = &v.omega(rev, 0), p.fxRow = &v.fx(rev, 0);
      p.fyRow = &v.fy(rev, 0), p.torqueRow = &v.torque(rev, 0), p.radiusRow = &v.radius(rev, 0);
      p.invMass = &v.invMass(rev, 0), p.invInertia = &v.invInertia(rev, 0);
    } else {
      // (16-byte aligned for the records' 16-byte accesses: scratchBytes leaves room)
      char* bytes = static_cast<char*>(
          team.team_scratch(int{Tag::level}).get_shmem_aligned(arrayBytes(maxParticles) + 64, 16));
      Real* base = reinterpret_cast<Real*>(bytes);
      p.disc = base;
      p.force = base + Local::kDisc * maxParticles;
      p.invMass = p.force + Local::kForce * maxParticles;
      p.invInertia = p.invMass + maxParticles;
      p.sxBuild = reinterpret_cast<float*>(base + kLocalArrays * maxParticles);
      p.syBuild = p.sxBuild + maxParticles;
      flags = reinterpret_cast<int*>(bytes + arrayBytes(maxParticles));
      cells = reinterpret_cast<StepCell*>(reinterpret_cast<char*>(flags) - kCellBytes);
      own = reinterpret_cast<CellOwnerState*>(cells + 2);
      p.loading = reinterpret_cast<Real*>(cells) - kLoadingValues;
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, kLoadingValues), [&](int k) {
        p.loading[k] =
            k < 4 ? v.cellH0(rev, k) : (k < 8 ? v.rateF(rev, k - 4) : v.targetStress(rev, k - 8));
      });
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
        p.setReduced(i, v.sx(rev, i), v.sy(rev, i));
        p.setVelocity(i, v.vx(rev, i), v.vy(rev, i)), p.omega(i) = v.omega(rev, i);
        p.radius(i) = v.radius(rev, i), p.invMass[i] = v.invMass(rev, i);
        p.invInertia[i] = v.invInertia(rev, i);
        p.sxBuild[i] = static_cast<float>(v.sxBuild(rev, i));
        p.syBuild[i] = static_cast<float>(v.syBuild(rev, i));
      });
    }
    // Forces start at zero; from then on the motion update zeroes each disc's force once it
    // has used it, which saves a pass and a barrier per step.
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n),
                         [&](int i) { p.fx(i) = 0, p.fy(i) = 0, p.torque(i) = 0; });
    Kokkos::single(Kokkos::PerTeam(team), [&]() {
      flags[kFlagRebuild] = v.rebuildFlag(rev);
      flags[kFlagRunaway] = 0;
    });
    // The cell owner: on Cuda the first thread of the team's last warp, whose share of the
    // motion update is the smallest (TeamThreadRange deals discs out in team-size strides:
    // 400 discs over 128 threads leave the fourth pass to the first warp only).
    const int cellOwner = team.team_size() > 32 ? team.team_size() - 32 : 0;
    const bool isCellOwner = team.team_rank() == cellOwner;
    team.team_barrier(); // (the loading in scratch)
    if (isCellOwner) {
      const M2 sigma = load(v.stress, rev), HBuildInv = load(v.cellHBuild, rev).inverse();
      setCellMatrix(own->sigma, sigma), setCellMatrix(own->HBuildInv, HBuildInv);
      // (taken + 1) mod checkEvery, carried along: a 64-bit remainder per step is a
      // software division on Cuda (measured: 2.8 % of the stall samples).
      const int checkPhase = static_cast<int>((v.stepsTaken(rev) + 1) % checkEvery);
      if (stepsPerLaunch > 0)
        updateCell(cells[0], load(v.cellF, rev), v.phase(rev), v.stepsLeft(rev), checkPhase, *own,
                   p, rev, dt, v.servoGain(rev), mask, v.relaxAfter(rev) != 0);
    }
    team.team_barrier();
    if (pairArrays()) listPairs(team, rev, n, flags);

    int lastStep = -1; // the last step begun: its cell is the REV's at the launch's end
    int completed = 0; // steps taken
    bool done = false; // at equilibrium: the relaxation phase ends
    for (int step = 0; step < stepsPerLaunch; ++step) {
      lastStep = step;
      const StepCell& cell = cells[step & 1];
      const M2 H = cellMatrix(cell.H), Hdot = cellMatrix(cell.Hdot);
      const P2 Hp = pairMatrix(H), Hdotp = pairMatrix(Hdot);
      Real cellShift = cell.cellShift;
      const int checkPhase = cell.checkPhase;

      // Neighbour list: rebuilt when a particle moved more than the skin allows, or when
      // the cell deformed enough to change pair distances by that much.
      if (flags[kFlagRebuild] || cellShift > Real(0.5) * skin) {
        if (pairArrays()) storePairs(team, rev, flags);
        rebuild(team, rev, n, H, p);
        const M2 Hinv = cellMatrix(cell.Hinv);
        cellShift = (H * Hinv - M2::identity()).frobenius() * largestReach(rev);
        if (isCellOwner) setCellMatrix(own->HBuildInv, Hinv); // (about 0 above)
        Kokkos::single(Kokkos::PerTeam(team), [&]() {
          store(v.cellHBuild, rev, H);
          flags[kFlagRebuild] = 0;
        });
        team.team_barrier();
        if (v.errorFlags(rev) != 0) break;
        if (pairArrays()) listPairs(team, rev, n, flags);
      }
      const Real dispLimit2 =
          (Real(0.45) * skin - Real(0.5) * cellShift) * (Real(0.45) * skin - Real(0.5) * cellShift);

      // The stress is needed every step only by the servo; otherwise at equilibrium checks
      // and when the launch ends (it is what the REV reports).
      const bool atCheck = checkPhase == 0; // (taken + 1) % checkEvery == 0
      const bool measure = mask != 0 || atCheck || step == stepsPerLaunch - 1;
      StepSums<Real> sums;
      // Discs: thread i sums its own pairs in registers, atomics only on the partners.
      const auto discForces = [&](int i, StepSums<Real>& acc) {
        const int count = v.nbCount(rev, i);
        const Real ri = p.radius(i);
        Real fxi = 0, fyi = 0, tqi = 0;
        for (int k = 0; k < count; ++k) {
          const int sk = slot(i, k), j = v.nbJ(rev, sk);
          PairForce f;
          if (!pairForce(i, j, v.nbFt(rev, sk), v.nbFlag(rev, sk), Hp, Hdotp, dt, p, f)) continue;
          fxi -= f.fjx, fyi -= f.fjy, tqi += torqueShare<Tag>(ri, f.ft);
          addToDisc<Tag>(p, j, f.fjx, f.fjy, torqueShare<Tag>(p.radius(j), f.ft));
          if (measure) addToSums(f, acc);
        }
        addToDisc<Tag>(p, i, fxi, fyi, tqi);
      };
      // Pairs: every thread one pair, the same work for each; j's share by atomics, i's by
      // addShareOfI (on the host, one thread: plain adds; a test path there, checked against
      // the disc loop).
      const bool pairs = pairLoop && flags[kFlagPairs] <= pairCapacity;
      const int items = pairs ? flags[kFlagPairs] : n;
      // Pair q (record ij, history ft and flag, updated in place): returns whether it touches.
      const auto pairWork = [&](int q, std::uint32_t ij, Real& ft, std::uint8_t& flag,
                                StepSums<Real>& acc) {
        const int i = static_cast<int>(ij & 0xFFFFu), j = static_cast<int>((ij >> 16) & 0x7FFFu);
        PairForce f;
        const bool touching = pairForce(i, j, ft, flag, Hp, Hdotp, dt, p, f);
        if constexpr (!kSerialTeam && !Tag::fixedSums) { // (warp sums: every lane takes part)
          addShareOfI<Tag>(p, i, touching ? -f.fjx : Real(0), touching ? -f.fjy : Real(0),
                           touching ? p.radius(i) * f.ft : Real(0), touching, q, items);
          if (!touching) return false;
        } else { // (no selects: an open pair adds nothing)
          if (!touching) return false;
          if constexpr (!kSerialTeam && Tag::fixedSums) {
            addPairFixed<Tag>(p, i, j, f.fjx, f.fjy, f.ft);
            if (measure) addToSums(f, acc);
            return true;
          }
          addToDisc<Tag>(p, i, -f.fjx, -f.fjy, p.radius(i) * f.ft);
        }
        addToDisc<Tag>(p, j, f.fjx, f.fjy, p.radius(j) * f.ft);
        if (measure) addToSums(f, acc);
        return true;
      };
      // Thread t takes the pairs t, t + T, t + 2T, ... (T threads: the order TeamThreadRange
      // would give it) and loads pair q + T's record (i | j << 16 | flag << 31, f_t) before it
      // computes pair q, so that the loads' latency (L1 or L2) overlaps with pair q's work:
      // +34 % on an H100 (1.585e10 against 1.181e10 particle-steps/s, docs/performance.md).
      // The history goes back as pairForce writes it: f_t of a touching pair, f_t of an open
      // one that was reset, the flag where it changed.
      const int teamThreads = team.team_size();
      const auto pairStrip = [&](int t, StepSums<Real>& acc) {
        // The REV's row of the pair arrays (the two have the same extents, so the same
        // LayoutRight offsets) as a 32-bit element index, once per strip: a view access
        // recomputes rev * stride and forms a 64-bit address in each access (profiled: 47
        // instructions per warp and pair for the loop's five; 40 with a 64-bit row offset;
        // about 20 with the 32-bit index, perf/data/ncu_gathers).
        // RevBatch::advance checks that the arrays have fewer than 2^32 elements.
        std::uint32_t* const ijAll = v.pairIJ.data();
        Real* const ftAll = v.pairFt.data();
        const std::uint32_t row =
            static_cast<std::uint32_t>(rev) * static_cast<std::uint32_t>(v.pairIJ.stride_0());
        const std::uint32_t T = static_cast<std::uint32_t>(teamThreads);
        const std::uint32_t last = row + static_cast<std::uint32_t>(items - 1); // (items >= 1)
        // Pair at's work and its history written back.
        const auto onePair = [&](std::uint32_t at, std::uint32_t ij, Real ft) {
          Real ftNew = ft;
          const std::uint8_t flag = static_cast<std::uint8_t>(ij >> 31);
          std::uint8_t flagNew = flag;
          const bool touching = pairWork(static_cast<int>(at - row), ij, ftNew, flagNew, acc);
          if (touching || flag != 0 || ft != Real(0)) ftAll[at] = ftNew; // (pairForce's)
          if (flagNew != flag) ijAll[at] = (ij & 0x7FFFFFFFu) | (std::uint32_t(flagNew) << 31);
        };
        // Unrolled by two, so that the record loaded ahead need not move into the current
        // one's registers; past the last pair the thread reloads its own record (always in
        // bounds, read before its own store) instead of branching around the loads.
        std::uint32_t at = row + static_cast<std::uint32_t>(t); // pair t's element
        std::uint32_t ij = ijAll[at];
        Real ft = ftAll[at];
        for (;;) {
          const std::uint32_t atB = at + T, loadB = atB <= last ? atB : at;
          const std::uint32_t ijB = ijAll[loadB];
          const Real ftB = ftAll[loadB];
          onePair(at, ij, ft);
          if (atB > last) break;
          const std::uint32_t atA = atB + T, loadA = atA <= last ? atA : atB;
          ij = ijAll[loadA], ft = ftAll[loadA];
          onePair(atB, ijB, ftB);
          if (atA > last) break;
          at = atA;
        }
      };
      bool forcesDone = false; // by the host SIMD pass
#if FEMXDEM_HOST_SIMD && !defined(__CUDA_ARCH__)
      if constexpr (kSerialTeam &&
                    (std::is_same<PairReal, Real>::value ||
                     (std::is_same<Real, double>::value && std::is_same<PairReal, float>::value))) {
        if (hostSimd && !pairLoop) {
          const int compact = hostCompactPairs && flags[kFlagPairs] <= pairCapacity
                                  ? flags[kFlagPairs]
                                  : -1; // (more than the arrays hold: the slots, until a rebuild)
          hostForces(rev, n, compact, H, Hdot, dt, p, measure, sums), forcesDone = true;
        }
      }
#endif
      if (forcesDone) {
        // sums and forces are in place
      } else if (pairs) { // (a team reduction costs shuffles and barriers: only when measuring)
        const int strips = items < teamThreads ? items : teamThreads;
        if (measure)
          Kokkos::parallel_reduce(Kokkos::TeamThreadRange(team, strips), pairStrip,
                                  Kokkos::Sum<StepSums<Real>>(sums));
        else
          Kokkos::parallel_for(Kokkos::TeamThreadRange(team, strips), [&](int t) {
            StepSums<Real> unused;
            pairStrip(t, unused);
          });
      } else if (measure) {
        Kokkos::parallel_reduce(Kokkos::TeamThreadRange(team, n), discForces,
                                Kokkos::Sum<StepSums<Real>>(sums));
      } else {
        Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
          StepSums<Real> unused;
          discForces(i, unused);
        });
      }
      team.team_barrier();

      // The cell read again from scratch: kept in registers across the contact loop, H and
      // its inverse would hold 16 of them there.
      const M2 Hm = cellMatrix(cell.H), Hinv = cellMatrix(cell.Hinv);
      StepSums<Real> motion;
      const auto integrate = [&](int i, StepSums<Real>& acc) {
        const auto wr = p.spinRadius(i); // (omega, radius)
        const Real ri = wr.b;
        Real Fx = discForce<Tag>(p.fx(i)), Fy = discForce<Tag>(p.fy(i)),
             T = discTorque<Tag>(p.torque(i), ri);
        p.fx(i) = 0, p.fy(i) = 0, p.torque(i) = 0; // ready for the next step's sums
        if (atCheck) acc.netForce += sqrt(Fx * Fx + Fy * Fy) + fabs(T) / ri;
        const auto vel = p.velocity(i);
        Real vxi = vel.a, vyi = vel.b, wi = wr.a;
        // Cundall local damping: each generalised force loses the fraction `damping` of
        // its magnitude against the current velocity (no effect on static states).
        Fx -= damping * fabs(Fx) * (vxi > 0 ? Real(1) : (vxi < 0 ? Real(-1) : Real(0)));
        Fy -= damping * fabs(Fy) * (vyi > 0 ? Real(1) : (vyi < 0 ? Real(-1) : Real(0)));
        T -= damping * fabs(T) * (wi > 0 ? Real(1) : (wi < 0 ? Real(-1) : Real(0)));
        vxi += Fx * p.invMass[i] * dt;
        vyi += Fy * p.invMass[i] * dt;
        wi += T * p.invInertia[i] * dt;
        p.setVelocity(i, vxi, vyi), p.omega(i) = wi;
        // A quasi-static disc never moves a tenth of its radius in one step: if it does,
        // the explicit scheme is unstable (time step) or the loading is far too fast.
        const Real step2 = (vxi * vxi + vyi * vyi) * dt * dt;
        if (!(step2 < Real(0.01) * ri * ri)) {
          flags[kFlagRunaway] = 1; // position left as it was: the run stops with an error
          return;
        }
        Real dsx, dsy;
        Hinv.apply(vxi * dt, vyi * dt, dsx, dsy);
        const auto s = p.reduced(i);
        const Real sxi = kernels::wrapUnit(s.a + dsx);
        const Real syi = kernels::wrapUnit(s.b + dsy);
        p.setReduced(i, sxi, syi);
        Real sxb, syb;
        if constexpr (kSerialTeam)
          sxb = v.sxBuild(rev, i), syb = v.syBuild(rev, i);
        else
          sxb = Real(p.sxBuild[i]), syb = Real(p.syBuild[i]);
        Real mx, my;
        Hm.apply(kernels::minimumImage(sxi - sxb), kernels::minimumImage(syi - syb), mx, my);
        if (mx * mx + my * my > dispLimit2) flags[kFlagRebuild] = 1;
      };
      bool moved = false;
#if FEMXDEM_HOST_SIMD && !defined(__CUDA_ARCH__)
      if constexpr (kSerialTeam) {
        if (hostSimd) { // whole vectors in lanes, the last few discs by the scalar update
          const int whole = n / static_cast<int>(xsimd::batch<Real>::size) *
                            static_cast<int>(xsimd::batch<Real>::size);
          const kernels::DiscMotion<Real> discs{p.sxRow,           p.syRow,      p.vxRow,
                                                p.vyRow,           p.omegaRow,   p.fxRow,
                                                p.fyRow,           p.torqueRow,  p.radiusRow,
                                                p.invMass,         p.invInertia, &v.sxBuild(rev, 0),
                                                &v.syBuild(rev, 0)};
          kernels::MotionFlags<Real> mf;
          kernels::integrateSimd(discs, 0, whole, damping, dt, Hm, Hinv, dispLimit2,
                                 atCheck ? &motion.netForce : nullptr, mf);
          if (mf.runaway) flags[kFlagRunaway] = 1;
          if (mf.rebuild) flags[kFlagRebuild] = 1;
          for (int i = whole; i < n; ++i)
            integrate(i, motion);
          moved = true;
        }
      }
#endif
      if (moved) {
        // positions, velocities and flags are in place
      } else if (atCheck) {
        Kokkos::parallel_reduce(Kokkos::TeamThreadRange(team, n), integrate,
                                Kokkos::Sum<StepSums<Real>>(motion));
      } else {
        Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
          StepSums<Real> unused;
          integrate(i, unused);
        });
      }
      // The owner: the stress of this step where it was measured (eq. 2), and the next
      // step's cell, which the barrier below hands to the team.
      if (isCellOwner) {
        if (measure) {
          const Real area = fabs(Hm.det());
          for (int c = 0; c < 4; ++c)
            own->sigma[c] = sums.s[c] / area;
        }
        if (step + 1 < stepsPerLaunch)
          updateCell(cells[(step + 1) & 1], cellMatrix(cell.F), cell.phase, cell.stepsLeft,
                     checkPhase + 1 == checkEvery ? 0 : checkPhase + 1, *own, p, rev, dt,
                     v.servoGain(rev), mask, v.relaxAfter(rev) != 0);
      }
      // Every thread's flag writes and positions, and the owner's writes, are visible after
      // this barrier.
      team.team_barrier();
      ++completed;
      if (atCheck) {
        const Real meanFn = sums.contacts > 0 ? sums.sumFn / sums.contacts : Real(0);
        unbalanced = meanFn > 0 ? (motion.netForce / n) / meanFn : Real(1e30);
      }
      // NaN velocities count as runaway (the comparison fails), so they stop every step.
      if (flags[kFlagRunaway] || !(unbalanced == unbalanced) || !(own->sigma[0] == own->sigma[0])) {
        errors |= kDiverged;
        break;
      }
      if (cell.phase == 0) break; // deformation phase ended, no relaxation asked
      if (cell.phase == 2 && atCheck && unbalanced < unbalancedTol) {
        bool ok = true;
        for (int c = 0; c < 4; ++c)
          if ((mask & (1 << c)) && fabs(own->sigma[c] - v.targetStress(rev, c)) > stressTolAbs)
            ok = false;
        if (ok) {
          done = true;
          break;
        }
      }
    }
    team.team_barrier();
    if (pairArrays()) storePairs(team, rev, flags);
    if constexpr (!kSerialTeam) {
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, n), [&](int i) {
        v.sx(rev, i) = p.sx(i), v.sy(rev, i) = p.sy(i);
        v.vx(rev, i) = p.vx(i), v.vy(rev, i) = p.vy(i), v.omega(rev, i) = p.omega(i);
        v.fx(rev, i) = discForce<Tag>(p.fx(i)), v.fy(rev, i) = discForce<Tag>(p.fy(i));
        v.torque(rev, i) = discTorque<Tag>(p.torque(i), p.radius(i));
      });
    }
    Kokkos::single(Kokkos::PerTeam(team), [&]() {
      if (lastStep >= 0) { // (no step begun: the REV's cell and loading are unchanged)
        const StepCell& cell = cells[lastStep & 1];
        store(v.cellF, rev, cellMatrix(cell.F));
        v.phase(rev) = done ? 0 : cell.phase;
        v.stepsLeft(rev) = cell.stepsLeft;
      }
      store(v.stress, rev, cellMatrix(own->sigma));
      v.stepsTaken(rev) += completed;
      v.unbalanced(rev) = unbalanced;
      v.rebuildFlag(rev) = flags[kFlagRebuild];
      v.errorFlags(rev) |= errors;
    });
  }
};

} // namespace femxdem::batch

namespace Kokkos {
template <class Real> struct reduction_identity<femxdem::batch::StepSums<Real>> {
  KOKKOS_FORCEINLINE_FUNCTION static femxdem::batch::StepSums<Real> sum() { return {}; }
};
} // namespace Kokkos
