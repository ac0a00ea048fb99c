#pragma once
// The structure-of-arrays storage of a RevBatch (docs/design.md, "The batch's layout"): one View
// per field, indexed (rev, particle) or (rev, slot), LayoutRight so that one REV's particles are
// contiguous (one thread walks them on the CPU; one team's threads coalesce over them on the GPU).
// The layout is chosen here and nowhere else.
#include <Kokkos_Core.hpp>

#include <cstdint>
#include <type_traits>

namespace femxdem::batch {

template <class MemSpace, class Real> struct RevBatchViews {
  using Layout = Kokkos::LayoutRight;
  // Neighbour slots of particle i: on the host one thread walks i's slots, so they are
  // contiguous per particle (i * maxNeighbours + k); on a GPU the team's threads take
  // consecutive particles, so slot k of consecutive particles is contiguous
  // (k * maxParticles + i) and their loads coalesce.
  static constexpr bool kSlotMajor = !std::is_same<MemSpace, Kokkos::HostSpace>::value;
  KOKKOS_INLINE_FUNCTION static int slotIndex(int i, int k, int maxParticles, int maxNeighbours) {
    return kSlotMajor ? k * maxParticles + i : i * maxNeighbours + k;
  }
  template <class T> using PerItem = Kokkos::View<T**, Layout, MemSpace>; // (rev, item)
  template <class T> using PerRev = Kokkos::View<T*, Layout, MemSpace>;   // (rev)

  // Particles, (rev, particle). Positions are reduced coordinates in [0,1)^2 (x = H s);
  // velocities are fluctuations about the affine field.
  PerItem<Real> sx, sy, vx, vy, omega;
  PerItem<Real> fx, fy, torque; // forces of the current step
  PerItem<Real> radius, invMass, invInertia;
  PerItem<Real> sxBuild, syBuild; // positions when the neighbour list was built
  PerItem<int> binOf, binList, binCount, binStart;

  // Half neighbour list with contact history, (rev, slotIndex(i, k)), j > i.
  PerItem<int> nbCount;         // (rev, particle)
  PerItem<int> nbJ;             // partner j
  PerItem<Real> nbFt;           // tangential force history
  PerItem<std::uint8_t> nbFlag; // bit 0: cohesive
  // Pair loop only (kernel option pair_loop; allocated by the first advance that uses it, empty
  // otherwise): the listed pairs of a REV, compact in disc order, so that a team's threads
  // take pairs rather than discs and read and write each pair's history coalesced. Filled
  // from the slots at every launch start and rebuild, written back to them before a rebuild
  // and at the launch end; never copied or stored. Capacity: pairIJ.extent(1) per REV.
  // i | (j << 16) | (cohesion flag << 31): j < 2^15 (RevBatch::advance runs the disc loop
  // for REVs of more discs), and the flag, nbFlag's bit 0, rides in the word the pair loop
  // reads anyway (one load per pair and step fewer than a byte array of its own).
  PerItem<std::uint32_t> pairIJ;
  PerItem<std::uint8_t> pairK; // the pair's slot k in i's list: slot(i, k)
  PerItem<Real> pairFt;        // nbFt of the pair during the launch

  // Per REV.
  PerRev<int> numParticles;
  PerRev<Real> maxRadius;
  PerRev<Real> timeStep;  // per REV: dtFactor sqrt(m_min / k) of its own smallest disc
  PerRev<Real> servoGain; // per REV: 1 / (E_est * servoTransits * wave transit of its cell)
  PerItem<Real> cellF, cellH0, cellHBuild; // (rev, 4), row-major 2x2
  PerItem<Real> rateF;                     // prescribed dF/dt during the deformation phase
  PerItem<Real> targetF;                   // F at the end of the deformation phase
  PerItem<Real> targetStress;              // for stress-controlled components
  PerRev<int> stressMask;                  // bit c: component c is stress-controlled
  PerRev<int> relaxAfter;                  // 0: idle when the deformation phase ends
  PerRev<int> phase; // 0 at equilibrium, 1 deforming, 2 relaxing, -1 halted (step limit)
  PerRev<std::int64_t> stepsLeft;  // deformation steps still to do
  PerRev<std::int64_t> stepsTaken; // DEM steps since the last imposeIncrement
  PerItem<Real> stress;            // (rev, 4) Love-Weber, compression positive
  PerRev<Real> unbalanced;         // mean |net force| / mean |f_n|
  PerRev<int> rebuildFlag;         // neighbour list must be rebuilt
  PerRev<int> errorFlags;          // RevError bits

  void allocate(int numRevs, int maxParticles, int maxNeighbours);
  void copyStateFrom(const RevBatchViews& o); // the state that commit/restore keep
};

enum RevError : int {
  kNeighbourOverflow = 1, // more partners than the neighbour capacity
  kCellTooSmall = 2,      // interaction range over half the cell width
  kDiverged = 4,          // NaN or runaway motion
};

template <class MemSpace, class Real>
void RevBatchViews<MemSpace, Real>::allocate(int numRevs, int maxParticles, int maxNeighbours) {
  const int n = numRevs, p = maxParticles, s = maxParticles * maxNeighbours;
  auto item = [&](auto& v, const char* label, int m) {
    using V = std::decay_t<decltype(v)>;
    v = V(std::string("femxdem::RevBatch::") + label, n, m);
  };
  auto rev = [&](auto& v, const char* label) {
    using V = std::decay_t<decltype(v)>;
    v = V(std::string("femxdem::RevBatch::") + label, n);
  };
  item(sx, "sx", p), item(sy, "sy", p), item(vx, "vx", p), item(vy, "vy", p);
  item(omega, "omega", p), item(fx, "fx", p), item(fy, "fy", p), item(torque, "torque", p);
  item(radius, "radius", p), item(invMass, "invMass", p), item(invInertia, "invInertia", p);
  item(sxBuild, "sxBuild", p), item(syBuild, "syBuild", p);
  item(binOf, "binOf", p), item(binList, "binList", p), item(binCount, "binCount", p);
  item(binStart, "binStart", p);
  item(nbCount, "nbCount", p), item(nbJ, "nbJ", s), item(nbFt, "nbFt", s);
  item(nbFlag, "nbFlag", s);
  item(pairIJ, "pairIJ", 0), item(pairK, "pairK", 0), item(pairFt, "pairFt", 0);
  rev(numParticles, "numParticles"), rev(maxRadius, "maxRadius");
  rev(timeStep, "timeStep"), rev(servoGain, "servoGain");
  item(cellF, "cellF", 4), item(cellH0, "cellH0", 4), item(cellHBuild, "cellHBuild", 4);
  item(rateF, "rateF", 4), item(targetF, "targetF", 4), item(targetStress, "targetStress", 4);
  rev(stressMask, "stressMask"), rev(phase, "phase"), rev(stepsLeft, "stepsLeft");
  rev(stepsTaken, "stepsTaken"), item(stress, "stress", 4), rev(unbalanced, "unbalanced");
  rev(rebuildFlag, "rebuildFlag"), rev(errorFlags, "errorFlags");
  rev(relaxAfter, "relaxAfter");
}

template <class MemSpace, class Real>
void RevBatchViews<MemSpace, Real>::copyStateFrom(const RevBatchViews& o) {
  // Everything a later advance reads; fx/fy/torque and the bins are recomputed.
  Kokkos::deep_copy(sx, o.sx), Kokkos::deep_copy(sy, o.sy);
  Kokkos::deep_copy(vx, o.vx), Kokkos::deep_copy(vy, o.vy), Kokkos::deep_copy(omega, o.omega);
  Kokkos::deep_copy(radius, o.radius), Kokkos::deep_copy(invMass, o.invMass);
  Kokkos::deep_copy(invInertia, o.invInertia);
  Kokkos::deep_copy(sxBuild, o.sxBuild), Kokkos::deep_copy(syBuild, o.syBuild);
  Kokkos::deep_copy(nbCount, o.nbCount), Kokkos::deep_copy(nbJ, o.nbJ);
  Kokkos::deep_copy(nbFt, o.nbFt), Kokkos::deep_copy(nbFlag, o.nbFlag);
  Kokkos::deep_copy(numParticles, o.numParticles), Kokkos::deep_copy(maxRadius, o.maxRadius);
  Kokkos::deep_copy(timeStep, o.timeStep), Kokkos::deep_copy(servoGain, o.servoGain);
  Kokkos::deep_copy(cellF, o.cellF), Kokkos::deep_copy(cellH0, o.cellH0);
  Kokkos::deep_copy(cellHBuild, o.cellHBuild), Kokkos::deep_copy(stress, o.stress);
  Kokkos::deep_copy(unbalanced, o.unbalanced), Kokkos::deep_copy(rebuildFlag, o.rebuildFlag);
  Kokkos::deep_copy(phase, o.phase), Kokkos::deep_copy(errorFlags, o.errorFlags);
}

} // namespace femxdem::batch
