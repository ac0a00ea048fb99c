#include "fem/Output.hpp"
#include "fem/Problem.hpp"

#include "fem/Kinematics.hpp"
#include "io/Hdf5File.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace femxdem::fem {

namespace fs = std::filesystem;

struct ResultWriter::Impl {
  fs::path dir;
  const Mesh& mesh;
  std::vector<std::string> columns;
  io::Hdf5File h5;
  std::ostringstream csv, grids;
  int steps = 0;
  bool finished = false;
  Impl(fs::path d, const Mesh& m, std::vector<std::string> c, io::Hdf5File file)
      : dir(std::move(d)), mesh(m), columns(std::move(c)), h5(std::move(file)) {}
  std::string xdmf() const;
  // The XDMF grids of step group g: the mesh's, into `grids`, and the Gauss points', into
  // `gaussGrids` (for a step that has them: results from before they were written have not).
  void addGrids(const std::string& g, double time);
  std::string gridXml(const std::string& g, double time) const;
  std::string gaussGridXml(const std::string& g, double time) const;
  std::ostringstream gaussGrids;
  void writeGaussPointMesh();
  // groups.csv: its header, then one row per step from the step's groups/* datasets.
  std::ostringstream groupsCsv;
  void groupsHeader();
  void addGroupsRow(const std::string& g, int step, double time);
};

namespace {
std::string dataItem(const std::string& path, std::size_t rows, int cols, bool isInt) {
  std::ostringstream s;
  s << "<DataItem Dimensions=\"" << rows;
  if (cols > 1) s << " " << cols;
  s << "\" NumberType=\"" << (isInt ? "Int" : "Float") << "\" Precision=\"" << (isInt ? 4 : 8)
    << "\" Format=\"HDF\">" << ResultWriter::kH5 << ":" << path << "</DataItem>";
  return s.str();
}
const char* const kCellFields[] = {"sigma_xx", "sigma_yy", "sigma_xy", "sigma_I",
                                   "sigma_II", "eps_xx",   "eps_yy",   "eps_xy",
                                   "eps_I",    "eps_II",   "eps_D"};
// The name ParaView shows for a stress field: its sign convention with it, so that a
// tension-positive Cauchy component is not read as a geomechanical (compression-positive)
// one. Strains keep their names (extension positive, as everywhere).
// "sigma_xx" -> "sigma_xx (tension +)", "sigma_1_compression_direction" ->
// "sigma_1 (compression +) direction".
std::string shownName(std::string field) {
  std::string suffix;
  const std::string dir = "_direction";
  if (field.size() > dir.size() && field.compare(field.size() - dir.size(), dir.size(), dir) == 0)
    field.resize(field.size() - dir.size()), suffix = " direction";
  if (field.rfind("sigma_", 0) != 0) return field + suffix;
  const auto c = field.find("_compression");
  if (c != std::string::npos) return field.substr(0, c) + " (compression +)" + suffix;
  return field + " (tension +)" + suffix;
}
// Compression-positive major and minor principal stresses sigma_1 >= sigma_2 and the
// direction of sigma_1 (3 components, z = 0) from the tension-positive principal values
// v_I >= v_II and the angle of v_I: sigma_1 = -v_II acts normal to v_I's direction.
void compressionPrincipal(double vI, double vII, double angleI, double& s1, double& s2,
                          double dir[3]) {
  s1 = -vII, s2 = -vI;
  dir[0] = -std::sin(angleI), dir[1] = std::cos(angleI), dir[2] = 0;
}
void attribute(std::ostringstream& x, const std::string& name, const char* type, const char* center,
               const std::string& path, std::size_t rows, int cols) {
  x << "    <Attribute Name=\"" << name << "\" AttributeType=\"" << type << "\" Center=\"" << center
    << "\">\n     " << dataItem(path, rows, cols, false) << "\n    </Attribute>\n";
}
// The per-point fields of the material that step g holds (its attribute point_fields,
// comma-separated names under g/gauss/).
std::vector<std::string> pointFieldNames(const io::Hdf5File& h5, const std::string& g) {
  std::vector<std::string> out;
  if (!h5.hasAttribute(g, "point_fields")) return out;
  std::stringstream in(h5.readAttributeString(g, "point_fields"));
  for (std::string n; std::getline(in, n, ',');)
    if (!n.empty()) out.push_back(n);
  return out;
}
} // namespace

std::string ResultWriter::Impl::gridXml(const std::string& g, double time) const {
  const auto nn = static_cast<std::size_t>(mesh.numNodes());
  const auto ne = static_cast<std::size_t>(mesh.numElements());
  std::ostringstream x;
  x << "   <Grid Name=\"" << g.substr(1) << "\" GridType=\"Uniform\">\n"
    << "    <Time Value=\"" << std::setprecision(12) << time << "\"/>\n"
    << "    <Topology TopologyType=\"Quadrilateral_8\" NumberOfElements=\"" << ne << "\">\n     "
    << dataItem("/mesh/topology", ne, 8, true) << "\n    </Topology>\n"
    << "    <Geometry GeometryType=\"XY\">\n     " << dataItem("/mesh/geometry", nn, 2, false)
    << "\n    </Geometry>\n"
    << "    <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">\n     "
    << dataItem(g + "/displacement", nn, 3, false) << "\n    </Attribute>\n";
  for (const char* n : kCellFields)
    attribute(x, shownName(n), "Scalar", "Cell", g + "/cell/" + n, ne, 1);
  attribute(x, shownName("sigma_I_direction"), "Vector", "Cell", g + "/cell/sigma_I_direction", ne,
            3);
  if (h5.exists(g + "/cell/sigma_1_compression")) {
    for (const char* n : {"sigma_1_compression", "sigma_2_compression"})
      attribute(x, shownName(n), "Scalar", "Cell", g + "/cell/" + n, ne, 1);
    attribute(x, shownName("sigma_1_compression_direction"), "Vector", "Cell",
              g + "/cell/sigma_1_compression_direction", ne, 3);
  }
  x << "   </Grid>\n";
  return x.str();
}

std::string ResultWriter::Impl::gaussGridXml(const std::string& g, double time) const {
  const auto np = static_cast<std::size_t>(mesh.numGaussPoints());
  std::ostringstream x;
  x << "   <Grid Name=\"" << g.substr(1) << "_gauss\" GridType=\"Uniform\">\n"
    << "    <Time Value=\"" << std::setprecision(12) << time << "\"/>\n"
    << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << np
    << "\" NodesPerElement=\"1\">\n     " << dataItem("/mesh/gauss_topology", np, 1, true)
    << "\n    </Topology>\n"
    << "    <Geometry GeometryType=\"XY\">\n     " << dataItem("/mesh/gauss_points", np, 2, false)
    << "\n    </Geometry>\n";
  attribute(x, "displacement", "Vector", "Node", g + "/gauss/displacement", np, 3);
  for (const char* n : {"sigma_1_compression", "sigma_2_compression"})
    attribute(x, shownName(n), "Scalar", "Node", g + "/gauss/" + n, np, 1);
  attribute(x, shownName("sigma_1_compression_direction"), "Vector", "Node",
            g + "/gauss/sigma_1_compression_direction", np, 3);
  attribute(x, "eps_D", "Scalar", "Node", g + "/gauss/eps_D", np, 1);
  for (const auto& n : pointFieldNames(h5, g))
    attribute(x, n, "Scalar", "Node", g + "/gauss/" + n, np, 1);
  x << "   </Grid>\n";
  return x.str();
}

void ResultWriter::Impl::addGrids(const std::string& g, double time) {
  grids << gridXml(g, time);
  if (h5.exists(g + "/gauss/displacement") && h5.exists("/mesh/gauss_points"))
    gaussGrids << gaussGridXml(g, time);
}

void ResultWriter::Impl::groupsHeader() {
  groupsCsv << "step,time";
  for (const auto& [name, edges] : mesh.boundaries)
    groupsCsv << "," << name << "_ux," << name << "_uy," << name << "_Rx," << name << "_Ry";
  groupsCsv << "\n";
}

void ResultWriter::Impl::addGroupsRow(const std::string& g, int step, double time) {
  groupsCsv << step << "," << std::setprecision(12) << time;
  for (const auto& [name, edges] : mesh.boundaries) {
    const std::string path = g + "/groups/" + name;
    if (!h5.exists(path)) { // a step of results from before groups were written
      groupsCsv << ",,,,";
      continue;
    }
    for (double v : h5.readDoubles(path))
      groupsCsv << "," << v;
  }
  groupsCsv << "\n";
}

void ResultWriter::Impl::writeGaussPointMesh() {
  const auto np = static_cast<std::uint64_t>(mesh.numGaussPoints());
  h5.write("/mesh/gauss_points", atGaussPoints(mesh, mesh.x), {np, 2});
  std::vector<std::int32_t> topo(np);
  for (std::uint64_t p = 0; p < np; ++p)
    topo[p] = static_cast<std::int32_t>(p);
  h5.write("/mesh/gauss_topology", topo);
}

std::string ResultWriter::Impl::xdmf() const {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n";
  // The Gauss points as a point set, one per integration point, with the values the
  // element averages of the mesh grid smooth over (the material's own fields among them).
  // ParaView opens both collections; readers that take one (meshio's TimeSeriesReader)
  // take the last, so the mesh comes last.
  const std::string gauss = gaussGrids.str();
  if (!gauss.empty())
    x << "  <Grid Name=\"gauss_points\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"
      << gauss << "  </Grid>\n";
  x << "  <Grid Name=\"steps\" GridType=\"Collection\" CollectionType=\"Temporal\">\n"
    << grids.str() << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x.str();
}

namespace {
void writeTextFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string() + " (a full disk?)");
}
} // namespace

ResultWriter::ResultWriter(const std::string& dir, const Mesh& mesh,
                           std::vector<std::string> curveColumns, const ResumeFrom& from) {
  const fs::path d(dir), src(from.dir);
  for (const char* f : {kH5, kCurve})
    if (!fs::is_regular_file(src / f))
      throw std::runtime_error("checkpoint '" + from.dir + "' has no " + f + " to go on from");
  // The checkpoint's copy must be whole before it replaces the .part of the killed run.
  io::Hdf5File::openRead((src / kH5).string());
  const fs::path part = d / (std::string(kH5) + ".part");
  fs::copy_file(src / kH5, part, fs::copy_options::overwrite_existing);
  impl_ = std::make_unique<Impl>(d, mesh, std::move(curveColumns),
                                 io::Hdf5File::openAppend((d / kH5).string()));
  Impl& im = *impl_;
  im.groupsHeader();
  std::ifstream in(src / kCurve);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(from.dir + "/" + kCurve + " is empty");
  std::string header;
  for (std::size_t i = 0; i < im.columns.size(); ++i)
    header += (i ? "," : "") + im.columns[i];
  if (line != header)
    throw std::runtime_error(from.dir + "/" + kCurve + " has the columns '" + line + "', not '" +
                             header + "'");
  im.csv << line << "\n";
  while (std::getline(in, line)) {
    char name[32];
    std::snprintf(name, sizeof name, "/step_%05d", im.steps);
    if (!im.h5.exists(name))
      throw std::runtime_error(from.dir + "/" + kH5 + " lacks " + name + " of its curve row " +
                               std::to_string(im.steps + 1));
    im.csv << line << "\n";
    im.addGrids(name, im.h5.readAttributeDouble(name, "time"));
    im.addGroupsRow(name, im.steps, im.h5.readAttributeDouble(name, "time"));
    ++im.steps;
  }
  if (!im.h5.exists("/mesh/gauss_points")) im.writeGaussPointMesh(); // results of an older run
}

int ResultWriter::steps() const {
  return impl_->steps;
}

std::string ResultWriter::curveText() const {
  return impl_->csv.str();
}

std::string ResultWriter::groupsText() const {
  return impl_->groupsCsv.str();
}

void ResultWriter::writeProvenance(
    const std::vector<std::pair<std::string, std::string>>& attributes) {
  Impl& im = *impl_;
  im.h5.createGroup("/provenance");
  for (const auto& [name, value] : attributes)
    im.h5.writeAttribute("/provenance", name, value);
}

void ResultWriter::snapshot(const std::string& dir) {
  Impl& im = *impl_;
  const fs::path d(dir);
  im.h5.flush();
  fs::copy_file(im.h5.openedPath(), d / kH5, fs::copy_options::overwrite_existing);
  writeTextFile(d / kCurve, im.csv.str());
  writeTextFile(d / kGroups, im.groupsCsv.str());
  writeTextFile(d / kXdmf, im.xdmf());
}

ResultWriter::ResultWriter(const std::string& dir, const Mesh& mesh,
                           std::vector<std::string> curveColumns, bool overwrite) {
  fs::path d(dir);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec || !fs::is_directory(d))
    throw std::runtime_error("output directory '" + dir + "' cannot be created: " + ec.message());
  // With overwrite the earlier results stay until finish() renames the new ones over them.
  for (const char* f : {kH5, kXdmf, kCurve, kGroups})
    if (fs::exists(d / f) && !overwrite)
      throw std::runtime_error("output directory '" + dir + "' already holds " + f +
                               " from an earlier run; choose another directory or allow "
                               "overwriting");
  impl_ = std::make_unique<Impl>(d, mesh, std::move(curveColumns),
                                 io::Hdf5File::create((d / kH5).string()));
  auto& h5 = impl_->h5;
  const auto nn = static_cast<std::uint64_t>(mesh.numNodes());
  const auto ne = static_cast<std::uint64_t>(mesh.numElements());
  h5.write("/mesh/geometry", mesh.x, {nn, 2});
  std::vector<std::int32_t> topo(mesh.conn.begin(), mesh.conn.end());
  h5.write("/mesh/topology", topo, {ne, 8});
  std::vector<std::int32_t> ids(mesh.elementIds.begin(), mesh.elementIds.end());
  h5.write("/mesh/element_ids", ids);
  h5.writeAttribute("/mesh", "source", mesh.source);
  impl_->writeGaussPointMesh();
  h5.writeAttribute("/", "tensor_order", std::string("xx,xy,yx,yy; stress Cauchy, tension +"));
  for (std::size_t i = 0; i < impl_->columns.size(); ++i)
    impl_->csv << (i ? "," : "") << impl_->columns[i];
  impl_->csv << "\n";
  impl_->groupsHeader();
}

ResultWriter::~ResultWriter() {
  if (impl_ && !impl_->finished) {
    std::error_code ec;
    fs::remove(impl_->dir / (std::string(kXdmf) + ".part"), ec);
    fs::remove(impl_->dir / (std::string(kCurve) + ".part"), ec);
    fs::remove(impl_->dir / (std::string(kGroups) + ".part"), ec);
  } // the Hdf5File removes its own .part
}

void ResultWriter::writeStep(const Solver& s, double time, const std::vector<double>& values,
                             const std::vector<PointField>& pointFields) {
  Impl& im = *impl_;
  if (values.size() != im.columns.size())
    throw std::invalid_argument("ResultWriter: curve row has the wrong number of columns");
  const Mesh& m = im.mesh;
  for (const auto& f : pointFields) {
    if (f.values.size() != static_cast<std::size_t>(m.numGaussPoints()))
      throw std::invalid_argument("ResultWriter: the point field '" + f.name + "' has " +
                                  std::to_string(f.values.size()) + " values for " +
                                  std::to_string(m.numGaussPoints()) + " Gauss points");
    if (f.name.empty() || f.name.find_first_of(",/ ") != std::string::npos)
      throw std::invalid_argument("ResultWriter: the point field name '" + f.name +
                                  "' is not a plain name (no comma, slash or space)");
  }
  char name[32];
  std::snprintf(name, sizeof name, "/step_%05d", im.steps);
  const std::string g = name;
  const auto nn = static_cast<std::uint64_t>(m.numNodes());
  const auto ne = static_cast<std::size_t>(m.numElements());
  const std::size_t np = 4 * ne;
  std::vector<double> u3(3 * nn, 0.0);
  for (std::size_t n = 0; n < nn; ++n)
    u3[3 * n] = s.displacement()[2 * n], u3[3 * n + 1] = s.displacement()[2 * n + 1];
  im.h5.write(g + "/displacement", u3, {nn, 3});
  const auto& F = s.gaussF();
  const auto& sig = s.gaussCauchy();
  std::vector<double> eps(4 * np), ps(3 * np), pe(3 * np), epsD(np);
  for (std::size_t p = 0; p < np; ++p) {
    const double* f = &F[4 * p];
    eps[4 * p] = f[0] - 1.0, eps[4 * p + 3] = f[3] - 1.0;
    eps[4 * p + 1] = eps[4 * p + 2] = 0.5 * (f[1] + f[2]);
    principal(&sig[4 * p], ps[3 * p], ps[3 * p + 1], ps[3 * p + 2]);
    principal(&eps[4 * p], pe[3 * p], pe[3 * p + 1], pe[3 * p + 2]);
    epsD[p] = pe[3 * p] - pe[3 * p + 1];
  }
  const auto np64 = static_cast<std::uint64_t>(np);
  im.h5.write(g + "/gauss/F", F, {np64, 4});
  im.h5.write(g + "/gauss/cauchy", sig, {np64, 4});
  im.h5.write(g + "/gauss/strain", eps, {np64, 4});
  im.h5.write(g + "/gauss/principal_stress", ps, {np64, 3});
  im.h5.write(g + "/gauss/principal_strain", pe, {np64, 3});
  im.h5.write(g + "/gauss/eps_D", epsD);
  std::vector<double> uG3(3 * np, 0.0), c1(np), c2(np), c1dir(3 * np);
  const auto uG = atGaussPoints(m, s.displacement());
  for (std::size_t p = 0; p < np; ++p) {
    uG3[3 * p] = uG[2 * p], uG3[3 * p + 1] = uG[2 * p + 1];
    compressionPrincipal(ps[3 * p], ps[3 * p + 1], ps[3 * p + 2], c1[p], c2[p], &c1dir[3 * p]);
  }
  im.h5.write(g + "/gauss/displacement", uG3, {np64, 3});
  im.h5.write(g + "/gauss/sigma_1_compression", c1);
  im.h5.write(g + "/gauss/sigma_2_compression", c2);
  im.h5.write(g + "/gauss/sigma_1_compression_direction", c1dir, {np64, 3});
  std::string names;
  for (const auto& f : pointFields) {
    im.h5.write(g + "/gauss/" + f.name, f.values);
    names += (names.empty() ? "" : ",") + f.name;
  }
  // Element averages.
  std::vector<std::pair<std::string, std::vector<double>>> cell; // kCellFields' order
  for (const char* n : kCellFields)
    cell.push_back({n, {}});
  std::vector<double> dirI(3 * ne, 0.0), cellC1(ne), cellC2(ne), cellC1dir(3 * ne);
  for (std::size_t e = 0; e < ne; ++e) {
    double sa[4] = {0, 0, 0, 0}, ea[4] = {0, 0, 0, 0};
    for (int q = 0; q < 4; ++q)
      for (int k = 0; k < 4; ++k)
        sa[k] += 0.25 * sig[4 * (4 * e + q) + k], ea[k] += 0.25 * eps[4 * (4 * e + q) + k];
    double s1, s2, a1, e1, e2, b1;
    principal(sa, s1, s2, a1);
    principal(ea, e1, e2, b1);
    const double v[11] = {sa[0], sa[3],  0.5 * (sa[1] + sa[2]), s1, s2, ea[0], ea[3], ea[1], e1,
                          e2,    e1 - e2};
    for (int k = 0; k < 11; ++k)
      cell[static_cast<std::size_t>(k)].second.push_back(v[k]);
    dirI[3 * e] = std::cos(a1), dirI[3 * e + 1] = std::sin(a1);
    compressionPrincipal(s1, s2, a1, cellC1[e], cellC2[e], &cellC1dir[3 * e]);
  }
  for (const auto& [n, v] : cell)
    im.h5.write(g + "/cell/" + n, v);
  im.h5.write(g + "/cell/sigma_I_direction", dirI, {ne, 3});
  im.h5.write(g + "/cell/sigma_1_compression", cellC1);
  im.h5.write(g + "/cell/sigma_2_compression", cellC2);
  im.h5.write(g + "/cell/sigma_1_compression_direction", cellC1dir, {ne, 3});
  // Every boundary group: its mean displacement and the resultant of the internal nodal
  // forces on its nodes, the force that the supports and loads there exert on the body
  // (a held group's reaction, a loaded group's load): the load-displacement curve of a
  // platen or a footing.
  for (const auto& [group, edges] : m.boundaries) {
    (void)edges;
    const auto r = groupResponse(m, group, s.displacement(), s.boundaryForce());
    im.h5.write(g + "/groups/" + group, std::vector<double>(r.begin(), r.end()));
  }
  im.h5.writeAttribute(g, "time", time);
  if (!names.empty()) im.h5.writeAttribute(g, "point_fields", names);
  im.addGrids(g, time);
  im.addGroupsRow(g, im.steps, time);
  for (std::size_t i = 0; i < values.size(); ++i) {
    im.h5.writeAttribute(g, im.columns[i], values[i]);
    im.csv << (i ? "," : "") << std::setprecision(12) << values[i];
  }
  im.csv << "\n";
  ++im.steps;
}

void ResultWriter::finish() {
  Impl& im = *impl_;
  im.h5.writeAttribute("/", "num_steps", static_cast<std::int64_t>(im.steps));
  writeTextFile(im.dir / (std::string(kXdmf) + ".part"), im.xdmf());
  writeTextFile(im.dir / (std::string(kCurve) + ".part"), im.csv.str());
  writeTextFile(im.dir / (std::string(kGroups) + ".part"), im.groupsCsv.str());
  im.h5.commit();
  fs::rename(im.dir / (std::string(kCurve) + ".part"), im.dir / kCurve);
  fs::rename(im.dir / (std::string(kGroups) + ".part"), im.dir / kGroups);
  // results.xdmf last: its presence marks a finished run.
  fs::rename(im.dir / (std::string(kXdmf) + ".part"), im.dir / kXdmf);
  im.finished = true;
}

} // namespace femxdem::fem
