#pragma once
// Results of a run in a directory: results.h5 (mesh, then one group per converged step),
// results.xdmf (a temporal collection ParaView opens as a time series), curve.csv and
// groups.csv (each boundary group's displacement and force).
// Everything is written under temporary names (".part") and only renamed by finish(): a
// directory with results.xdmf in it is a finished run. A writer destroyed before finish()
// removes its temporary files.
//
// Per step (HDF5 group /step_NNNNN, attributes time, the curve columns and point_fields):
//   displacement       nodes x 3 (ux, uy, 0: three components so ParaView can warp by it)
//   gauss/F, gauss/cauchy, gauss/strain    points x 4 (xx, xy, yx, yy); strain = sym(F) - I
//   gauss/principal_stress, gauss/principal_strain   points x 3 (v_I >= v_II, angle of I)
//   gauss/eps_D        points: eps_I - eps_II
//   gauss/sigma_1_compression, gauss/sigma_2_compression   points: the principal stresses
//                      as geomechanics counts them, compression positive, sigma_1 >= sigma_2
//   gauss/sigma_1_compression_direction    points x 3: the unit direction of sigma_1
//   gauss/displacement points x 3, interpolated at the Gauss points
//   gauss/NAME         points: the material's own fields (BatchedMaterial::pointFields: the
//                      REVs' coordination and cohesive_fraction), named in point_fields
//   cell/*             element averages of the Gauss values (principal values of the
//                      averaged tensor), the XDMF cell attributes.
//   groups/NAME        per boundary group: mean ux, mean uy, and Rx, Ry, the resultant of
//                      the internal nodal forces on its nodes (the force the supports and
//                      loads there exert on the body), also in groups.csv, a row per step:
//                      step,time,NAME_ux,NAME_uy,NAME_Rx,NAME_Ry,... (groups in name order)
// /provenance (attributes): what made the results: femxdem's version, the git commit and
//                      configuration of its build, the command, every setting of the run
//                      (as a checkpoint records them), the mesh's and the REV's fingerprints
//                      and the REV's contact parameters.
// /mesh holds the nodes (geometry), the Q8 elements (topology), element_ids and the Gauss
// points' reference coordinates (gauss_points, points x 2, in the solver's order). The XDMF
// has two temporal collections: "steps", the mesh with the cell fields, and "gauss_points",
// a point set with the Gauss values. Each stress field carries its convention in the name
// ParaView shows: "sigma_xx (tension +)", "sigma_1 (compression +)".
#include "fem/Mesh.hpp"
#include "fem/Solver.hpp"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace femxdem::fem {

class ResultWriter {
public:
  // Creates dir if needed; throws if it already holds results.xdmf, results.h5 or curve.csv
  // (a finished run) unless overwrite is set, and then keeps them until finish() replaces
  // them.
  ResultWriter(const std::string& dir, const Mesh& mesh, std::vector<std::string> curveColumns,
               bool overwrite = false);
  // Goes on from the results a snapshot() wrote into `from.dir` (a checkpoint): the steps
  // there are the first steps of this writer. Throws if that directory lacks them. The
  // results of an earlier run in dir (an --overwrite run resumed) stay until finish().
  struct ResumeFrom {
    std::string dir;
  };
  ResultWriter(const std::string& dir, const Mesh& mesh, std::vector<std::string> curveColumns,
               const ResumeFrom& from);
  ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  // One converged state; curveValues go to curve.csv and to the step's attributes,
  // pointFields (one value per Gauss point each) under gauss/.
  void writeStep(const Solver& solver, double time, const std::vector<double>& curveValues,
                 const std::vector<PointField>& pointFields = {});
  // How the results were made, as string attributes of the group /provenance of results.h5
  // (the program, its build, every setting of the run, its inputs' fingerprints). Call once,
  // before the first step; a writer that goes on from a snapshot has its run's already.
  void writeProvenance(const std::vector<std::pair<std::string, std::string>>& attributes);
  // Publishes the files (renames them, results.xdmf last); nothing is visible before.
  void finish();
  // Complete copies of the files as they stand (the steps written so far) in
  // `dir`, which must exist: the results of a run that has not finished (a checkpoint).
  void snapshot(const std::string& dir);
  int steps() const;
  // curve.csv and groups.csv as they stand (the steps written so far).
  std::string curveText() const;
  std::string groupsText() const;

  static constexpr const char* kH5 = "results.h5";
  static constexpr const char* kXdmf = "results.xdmf";
  static constexpr const char* kCurve = "curve.csv";
  static constexpr const char* kGroups = "groups.csv";

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace femxdem::fem
