// Results directory: HDF5 + XDMF time series + curve.csv, read back.
#include "fem/AnalyticMaterials.hpp"
#include "fem/Biaxial.hpp"
#include "fem/Checkpoint.hpp"
#include "fem/Output.hpp"
#include "io/Hdf5File.hpp"
#include "io/OutputFiles.hpp"

#include <doctest/doctest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

using namespace femxdem::fem;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Minimal XML well-formedness check: every start tag is closed in order.
bool wellFormed(const std::string& xml) {
  std::vector<std::string> stack;
  std::regex tag(R"(<(/?)([A-Za-z_][\w]*)[^>]*?(/?)>)");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), tag); it != std::sregex_iterator();
       ++it) {
    const auto& m = *it;
    if (m[1] == "/") {
      if (stack.empty() || stack.back() != m[2]) return false;
      stack.pop_back();
    } else if (m[3] != "/") {
      stack.push_back(m[2]);
    }
  }
  return stack.empty();
}
} // namespace

TEST_CASE("biaxial results: XDMF time series whose datasets exist in the HDF5 file") {
  const fs::path dir = fs::temp_directory_path() / "femxdem_test_output";
  fs::remove_all(dir);
  const Mesh m = structuredRectangle(2, 4, 1.0, 2.0);
  NeoHookean mat(static_cast<std::size_t>(m.numGaussPoints()), {1000.0, 0.3});
  BiaxialOptions o;
  o.steps = 3;
  o.isotropicSteps = 2;
  int written = 0;
  {
    ResultWriter w(dir.string(), m, {"eps1", "q_over_sigma0"});
    runBiaxial(m, mat, o, [&](const Solver& s, const StepReport*, const BiaxialPoint& p) {
      // A material field of the kind the REVs give (here the point's index), from step 2 on.
      std::vector<PointField> fields;
      if (written >= 2) {
        fields.push_back({"coordination", {}});
        for (int g = 0; g < m.numGaussPoints(); ++g)
          fields.back().values.push_back(g + 0.5);
      }
      if (written == 3) {
        auto bad = fields;
        bad[0].values.pop_back();
        CHECK_THROWS_WITH_AS(w.writeStep(s, p.time, {p.eps1, p.qOverSigma0}, bad),
                             doctest::Contains("has 31 values for 32 Gauss points"),
                             std::invalid_argument);
        bad = fields;
        bad[0].name = "a,b";
        CHECK_THROWS_AS(w.writeStep(s, p.time, {p.eps1, p.qOverSigma0}, bad),
                        std::invalid_argument);
      }
      w.writeStep(s, p.time, {p.eps1, p.qOverSigma0}, fields);
      ++written;
    });
    CHECK_FALSE(fs::exists(dir / ResultWriter::kXdmf)); // nothing looks finished yet
    CHECK_FALSE(fs::exists(dir / ResultWriter::kCurve));
    w.finish();
  }
  CHECK(written == 1 + 2 + 3);
  for (const auto& e : fs::directory_iterator(dir))
    CHECK(e.path().extension() != ".part");

  const std::string xml = slurp(dir / ResultWriter::kXdmf);
  CHECK(wellFormed(xml));
  CHECK(xml.find("CollectionType=\"Temporal\"") != std::string::npos);
  CHECK(xml.find("TopologyType=\"Quadrilateral_8\"") != std::string::npos);
  const std::regex timeRe(R"re(<Time Value="([^"]+)")re");
  int grids = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), timeRe); it != std::sregex_iterator();
       ++it)
    ++grids;
  CHECK(grids == 2 * written); // the mesh's and the Gauss points' grid of every step
  CHECK(xml.find("Name=\"gauss_points\"") != std::string::npos);
  CHECK(xml.find("TopologyType=\"Polyvertex\"") != std::string::npos);
  // Each stress field shows its sign convention.
  CHECK(xml.find("Name=\"sigma_xx (tension +)\"") != std::string::npos);
  CHECK(xml.find("Name=\"sigma_1 (compression +)\"") != std::string::npos);
  CHECK(xml.find("Name=\"sigma_xx\"") == std::string::npos);

  // Every DataItem: read the dataset it names and compare its dimensions.
  const auto h5 = femxdem::io::Hdf5File::openRead((dir / ResultWriter::kH5).string());
  const std::regex item(
      R"re(<DataItem Dimensions="([0-9 ]+)" NumberType="(\w+)"[^>]*>results\.h5:([^<]+)</DataItem>)re");
  int items = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator();
       ++it, ++items) {
    std::istringstream ds((*it)[1].str());
    std::vector<std::uint64_t> want, dims;
    for (std::uint64_t d; ds >> d;)
      want.push_back(d);
    const std::string path = (*it)[3];
    std::size_t count;
    if ((*it)[2] == "Int")
      count = h5.readInts(path, &dims).size();
    else
      count = h5.readDoubles(path, &dims).size();
    CHECK_MESSAGE(dims == want, path);
    std::size_t prod = 1;
    for (auto d : want)
      prod *= d;
    CHECK(count == prod);
  }
  // Mesh grid: topology, geometry, displacement, 12 cell fields and 3 compression-positive
  // ones; Gauss grid: topology, geometry, displacement, sigma_1, sigma_2, sigma_1's
  // direction, eps_D, and coordination where the step had it (all but the first 2).
  CHECK(items == written * (3 + 12 + 3) + written * 7 + (written - 2));

  // Content: last step's eps_D and curve.csv agree with the run.
  const auto epsD = h5.readDoubles("/step_00005/gauss/eps_D");
  CHECK(epsD.size() == 32);
  CHECK(epsD[0] > 0.04); // homogeneous: eps_I - eps_II ~ 0.05 axial + lateral expansion
  // Compression-positive principal stresses are the tension-positive ones negated and
  // swapped; sigma_1 of a vertical compression is vertical.
  const auto ps = h5.readDoubles("/step_00005/gauss/principal_stress");
  const auto s1 = h5.readDoubles("/step_00005/gauss/sigma_1_compression");
  const auto s2 = h5.readDoubles("/step_00005/gauss/sigma_2_compression");
  const auto d1 = h5.readDoubles("/step_00005/gauss/sigma_1_compression_direction");
  for (std::size_t p = 0; p < 32; ++p) {
    CHECK(s1[p] == -ps[3 * p + 1]);
    CHECK(s2[p] == -ps[3 * p]);
    CHECK(s1[p] >= s2[p]);
    CHECK(std::abs(d1[3 * p + 1]) == doctest::Approx(1.0).epsilon(1e-9));
  }
  CHECK(s1[0] > 1.0); // sigma0 = 1 laterally, more axially
  // The Gauss points' displacement is the nodal one interpolated. The test is homogeneous
  // with the bottom at y = 0, so u_y = c y at every point, c the total vertical strain
  // (the isotropic stage's and eps1); the quadratic elements interpolate that exactly.
  const auto gp = h5.readDoubles("/mesh/gauss_points");
  const auto ug = h5.readDoubles("/step_00005/gauss/displacement");
  CHECK(gp.size() == 64);
  const double c = ug[1] / gp[1], eps1 = h5.readAttributeDouble("/step_00005", "eps1");
  CHECK(c < -eps1);
  for (std::size_t p = 0; p < 32; ++p)
    CHECK(ug[3 * p + 1] == doctest::Approx(c * gp[2 * p + 1]).epsilon(1e-9));
  const auto z = h5.readDoubles("/step_00005/gauss/coordination");
  CHECK(z[31] == 31.5);
  CHECK(h5.readAttributeString("/step_00005", "point_fields") == "coordination");
  CHECK_FALSE(h5.exists("/step_00001/gauss/coordination"));
  const std::string csv = slurp(dir / ResultWriter::kCurve);
  CHECK(csv.rfind("eps1,q_over_sigma0\n", 0) == 0);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == written + 1);

  // groups.csv: per step and boundary group the mean displacement and the force on the
  // body. Vertical equilibrium: what the top platen exerts the bottom supports take back;
  // the right side carries the pressure sigma0 = 1 over the current height (about 2).
  std::istringstream groups(slurp(dir / ResultWriter::kGroups));
  std::string header, row, last;
  std::getline(groups, header);
  CHECK(header == "step,time,bottom_ux,bottom_uy,bottom_Rx,bottom_Ry,left_ux,left_uy,left_Rx,"
                  "left_Ry,right_ux,right_uy,right_Rx,right_Ry,top_ux,top_uy,top_Rx,top_Ry");
  int rows = 0;
  while (std::getline(groups, row))
    ++rows, last = row;
  CHECK(rows == written);
  std::vector<double> v;
  std::stringstream fields(last);
  for (std::string f; std::getline(fields, f, ',');)
    v.push_back(std::stod(f));
  REQUIRE(v.size() == 18);
  const double sigma1 = 1.0 + h5.readAttributeDouble("/step_00005", "q_over_sigma0");
  const double width = 1.0 + v[10]; // the right side's mean ux: the sample's new width
  CHECK(v[0] == 5);
  CHECK(v[17] == doctest::Approx(-sigma1 * width).epsilon(1e-6)); // top_Ry: the platen
  CHECK(v[5] == doctest::Approx(-v[17]).epsilon(1e-8));           // bottom_Ry
  CHECK(v[12] == doctest::Approx(-(2.0 + v[15])).epsilon(1e-6));  // right_Rx = -sigma0 H
  CHECK(v[15] < 0);                                               // the top went down
  fs::remove_all(dir);
}

TEST_CASE("an unfinished writer leaves no result files; finished results are not overwritten") {
  const fs::path dir = fs::temp_directory_path() / "femxdem_test_output_abort";
  fs::remove_all(dir);
  const Mesh m = structuredRectangle(1, 2, 1.0, 2.0);
  { ResultWriter w(dir.string(), m, {"eps1"}); } // destroyed without finish(): a failed run
  CHECK(fs::is_empty(dir));
  {
    ResultWriter w(dir.string(), m, {"eps1"});
    w.finish();
  }
  CHECK_THROWS_WITH(ResultWriter(dir.string(), m, {"eps1"}), doctest::Contains("earlier run"));
  CHECK_NOTHROW(ResultWriter(dir.string(), m, {"eps1"}, true));
  fs::remove_all(dir);
}

TEST_CASE("overwrite keeps the earlier results until the new ones replace them") {
  const fs::path dir = fs::temp_directory_path() / "femxdem_test_output_overwrite";
  fs::remove_all(dir);
  const Mesh m = structuredRectangle(1, 2, 1.0, 2.0);
  {
    ResultWriter w(dir.string(), m, {"eps1"});
    w.finish();
  }
  const std::string before = slurp(dir / ResultWriter::kCurve);
  {
    ResultWriter w(dir.string(), m, {"eps1", "q"}, true); // a new run that dies unfinished
    CHECK(slurp(dir / ResultWriter::kCurve) == before);
  }
  CHECK(slurp(dir / ResultWriter::kCurve) == before);
  CHECK(fs::exists(dir / ResultWriter::kXdmf));
  {
    ResultWriter w(dir.string(), m, {"eps1", "q"}, true);
    w.finish();
  }
  CHECK(slurp(dir / ResultWriter::kCurve).rfind("eps1,q\n", 0) == 0);
  fs::remove_all(dir);
}

TEST_CASE("checkpoints remove their own entries only") {
  const fs::path run = fs::temp_directory_path() / "femxdem_test_checkpoint_own";
  fs::remove_all(run);
  CheckpointDir cp(run.string());
  fs::create_directories(cp.root());
  { std::ofstream(fs::path(cp.root()) / "notes.txt") << "a user's file\n"; }
  fs::create_directories(fs::path(cp.root()) / "step_00001.part"); // a killed attempt
  auto fill = [](const std::string& d) { std::ofstream(fs::path(d) / "state.h5") << "x"; };
  cp.write(2, fill);
  cp.write(3, fill);
  CHECK(cp.latest() == (fs::path(cp.root()) / "step_00003").string());
  CHECK(!fs::exists(fs::path(cp.root()) / "step_00002"));
  CHECK(!fs::exists(fs::path(cp.root()) / "step_00001.part"));
  CHECK(fs::exists(fs::path(cp.root()) / "notes.txt"));
  cp.clear();
  CHECK(!fs::exists(fs::path(cp.root()) / "step_00003"));
  CHECK(fs::exists(fs::path(cp.root()) / "notes.txt")); // the folder stays for it
  fs::remove(fs::path(cp.root()) / "notes.txt");
  cp.clear();
  CHECK(!fs::exists(cp.root())); // nothing else in it: removed
  fs::remove_all(run);
}

TEST_CASE("a checkpoint keeps the floor of the cut attempts in force; older ones have none") {
  const fs::path dir = fs::temp_directory_path() / "femxdem_test_floor_state";
  fs::remove_all(dir);
  fs::create_directories(dir);
  BiaxialState s;
  s.solver.u = s.solver.stageStart = {0.0, 1e-3};
  s.solver.F = {1, 0, 0, 1};
  s.solver.sigma = s.solver.fint = {0, 0, 0, 0};
  s.solver.stage = 1, s.solver.step = 3, s.solver.totalSteps = 4;
  s.solver.loadFactor = 0.25, s.solver.nextIncrement = 0.125;
  s.solver.residualFloor = 0.0131;
  s.solver.lastStepDu = {2e-4, -1e-4}, s.solver.lastStepIncrement = 0.0625;
  const std::string path = (dir / "state.h5").string();
  {
    auto f = femxdem::io::Hdf5File::create(path);
    writeBiaxialState(f, "/biaxial", s);
    f.commit();
  }
  {
    const auto back = readBiaxialState(femxdem::io::Hdf5File::openRead(path), "/biaxial").solver;
    CHECK(back.residualFloor == 0.0131);
    // SolverOptions::extrapolate's last step, exactly.
    CHECK(back.lastStepIncrement == 0.0625);
    CHECK(back.lastStepDu == s.solver.lastStepDu);
  }
  // A checkpoint written before the attribute existed: no floor in force.
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    CHECK(H5Adelete_by_name(f, "/biaxial/solver", "residual_floor", H5P_DEFAULT) >= 0);
    CHECK(H5Adelete_by_name(f, "/biaxial/solver", "last_step_increment", H5P_DEFAULT) >= 0);
    H5Fclose(f);
  }
  {
    // One written before: no floor in force, and no last step to extrapolate from.
    const auto back = readBiaxialState(femxdem::io::Hdf5File::openRead(path), "/biaxial").solver;
    CHECK(back.residualFloor == 0.0);
    CHECK(back.lastStepIncrement == 0.0);
    CHECK(back.lastStepDu.empty());
  }
  fs::remove_all(dir);
}

TEST_CASE("outputs: refused when they are inputs or cannot be created; written whole") {
  using femxdem::io::checkOutputFolder;
  using femxdem::io::checkOutputs;
  using femxdem::io::OutputError;
  using femxdem::io::TextOutput;
  const fs::path dir = fs::temp_directory_path() / "femxdem_test_outputs";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string in = (dir / "rev.h5").string();
  { std::ofstream(in) << "input"; }
  // The same file under another spelling, and a file that does not exist yet.
  CHECK_THROWS_WITH_AS(checkOutputs({{"--rev", in}}, {{"--out", (dir / "." / "rev.h5").string()}}),
                       doctest::Contains("is also the input --rev"), OutputError);
  CHECK_THROWS_WITH_AS(checkOutputs({}, {{"--csv", (dir / "c.csv").string()},
                                         {"--out", (dir / "x" / ".." / "c.csv").string()}}),
                       doctest::Contains("the same file"), OutputError);
  CHECK_THROWS_WITH_AS(checkOutputs({}, {{"--csv", (dir / "none" / "c.csv").string()}}),
                       doctest::Contains("does not exist"), OutputError);
  CHECK_THROWS_WITH_AS(checkOutputs({}, {{"--csv", dir.string()}}),
                       doctest::Contains("is a folder"), OutputError);
  CHECK_THROWS_WITH_AS(checkOutputFolder({"--out", in}, {}), doctest::Contains("is a file"),
                       OutputError);
  CHECK_NOTHROW(checkOutputs({{"--rev", in}}, {{"--csv", (dir / "c.csv").string()}}));
  CHECK_NOTHROW(checkOutputFolder({"--out", (dir / "run").string()}, {{"--rev", in}}));
  CHECK(fs::directory_iterator(dir) != fs::directory_iterator()); // only rev.h5 there
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
  // A TextOutput publishes only on commit; uncommitted, the earlier file is kept.
  const fs::path csv = dir / "c.csv";
  { std::ofstream(csv) << "earlier\n"; }
  {
    TextOutput out(csv.string());
    out.stream() << "half";
    out.flush();
    CHECK(slurp(csv) == "earlier\n");
  }
  CHECK(slurp(csv) == "earlier\n");
  CHECK(!fs::exists(csv.string() + ".part"));
  {
    TextOutput out(csv.string());
    out.stream() << "new\n";
    out.commit();
  }
  CHECK(slurp(csv) == "new\n");
  fs::remove_all(dir);
}
