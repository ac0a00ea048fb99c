#pragma once
// The problem file of `femxdem fem solve PROBLEM.toml` (docs/problems.md): the mesh, the
// material and the load stages of a plane-strain boundary-value problem, in TOML:
//
//   [mesh]                       structured = "NXxNY", width, height; or file = "x.msh"
//   [material]                   law = "elastic" | "neo-hookean", E, nu; or rev = "r.h5"
//                                (rev_seeds = [1, 2, 3]); optional, the command line's else
//   [material.REGION]            the same for the elements of a physical surface
//   [initial]                    optional: unit_weight (gravity, -y, every stage), and
//                                stress = "geostatic" with k0, surcharge, surface
//   [[stage]]                    name, steps, and per boundary group an inline table:
//   top = { uy = -0.01 }         ux, uy (increment over the stage), strain_x, strain_y with
//                                strain_from (a nominal strain), pressure, pressure_start
//
// Files it names are relative to the problem file's folder. What is read is TOML's one-line
// subset: comments, [table] and [[stage]] headers, key = value with numbers, strings,
// booleans, one-line arrays of numbers and one-line inline tables. (toml++ does not compile
// under nvcc, which builds every file of the Cuda build; apps/main.cpp.) Anything else, an
// unknown table or key, a value of the wrong kind: std::invalid_argument naming the file,
// the line and the fix.
#include "fem/Problem.hpp"

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace femxdem::apps {

// A material of the problem file: an analytic law (E, nu: NaN where not given), or a REV
// file (resolved) and its seeds.
struct MaterialSpec {
  std::string law, rev;
  double E = std::numeric_limits<double>::quiet_NaN(),
         nu = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> revSeeds;
  int line = 0; // of its table header
};

struct ProblemFile {
  std::string path;
  fem::Problem problem;
  // The mesh: a gmsh file (resolved against the problem's folder), or a structured
  // rectangle of nx x ny Q8 on [0, width] x [0, height].
  std::string meshFile;
  int nx = 0, ny = 0;
  double width = 1.0, height = 1.0;
  // [material], where the file has one: an analytic law (E, nu: NaN where not given), or
  // the REV file (resolved) and its seeds.
  bool hasMaterial = false;
  std::string law, rev;
  double E = std::numeric_limits<double>::quiet_NaN(),
         nu = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> revSeeds;
  // [material.REGION]: the material of the elements of a physical surface of the mesh, in
  // the file's order; the elements in none of them take [material] (or the command line's).
  std::vector<std::pair<std::string, MaterialSpec>> regionMaterials;
};

ProblemFile readProblemFile(const std::string& path);

} // namespace femxdem::apps
