#include "batch/RevSnapshot.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace femxdem::batch {

std::string revSnapshotVtp(const RevState& s) {
  const auto n = static_cast<std::size_t>(s.numParticles());
  const std::size_t m = s.ci.size();
  const auto& H = s.H; // cell vectors are the columns: a = (H0, H2), b = (H1, H3)
  const double det = H[0] * H[3] - H[1] * H[2];
  std::vector<double> px(s.x.begin(), s.x.end()), py(s.y.begin(), s.y.end());
  std::vector<std::size_t> far(m); // the point each contact's line ends at
  std::vector<long> disc(n);       // the disc each point is (an image's: its partner's)
  for (std::size_t p = 0; p < n; ++p)
    disc[p] = static_cast<long>(p);
  for (std::size_t c = 0; c < m; ++c) {
    const auto i = static_cast<std::size_t>(s.ci[c]), j = static_cast<std::size_t>(s.cj[c]);
    double dx = s.x[j] - s.x[i], dy = s.y[j] - s.y[i];
    // The branch vector to the nearest periodic image of j: in cell coordinates, each
    // component brought into [-1/2, 1/2].
    double a = (H[3] * dx - H[1] * dy) / det, b = (-H[2] * dx + H[0] * dy) / det;
    const double ra = std::round(a), rb = std::round(b);
    if (ra == 0.0 && rb == 0.0) {
      far[c] = j;
      continue;
    }
    a -= ra, b -= rb;
    dx = H[0] * a + H[1] * b, dy = H[2] * a + H[3] * b;
    far[c] = px.size();
    px.push_back(s.x[i] + dx), py.push_back(s.y[i] + dy);
    disc.push_back(static_cast<long>(j));
  }
  const std::size_t corner = px.size();
  const double cx[4] = {0, H[0], H[0] + H[1], H[1]}, cy[4] = {0, H[2], H[2] + H[3], H[3]};
  for (int k = 0; k < 4; ++k)
    px.push_back(cx[k]), py.push_back(cy[k]), disc.push_back(-1);
  const std::size_t points = px.size(), lines = m + 1;
  std::ostringstream o;
  o.precision(12);
  o << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n"
    << "<Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"" << n << "\" NumberOfLines=\""
    << lines << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  o << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t p = 0; p < points; ++p)
    o << px[p] << " " << py[p] << " 0\n";
  o << "</DataArray></Points>\n<PointData Scalars=\"radius\">\n"
    << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t p = 0; p < points; ++p)
    o << (p < n ? s.r[p] : 0.0) << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"disc\" format=\"ascii\">\n";
  for (std::size_t p = 0; p < points; ++p)
    o << disc[p] << "\n";
  o << "</DataArray>\n</PointData>\n<CellData Scalars=\"f_n\">\n";
  auto cellArray = [&](const char* type, const char* name, auto ofDisc, auto contact, auto cell) {
    o << "<DataArray type=\"" << type << "\" Name=\"" << name << "\" format=\"ascii\">\n";
    for (std::size_t p = 0; p < n; ++p)
      o << ofDisc << "\n";
    for (std::size_t c = 0; c < m; ++c)
      o << contact(c) << "\n";
    o << cell << "\n</DataArray>\n";
  };
  cellArray(
      "Int32", "kind", 0, [](std::size_t) { return 1; }, 2);
  cellArray(
      "Float64", "f_n", 0.0, [&](std::size_t c) { return c < s.fn.size() ? s.fn[c] : 0.0; }, 0.0);
  cellArray(
      "Float64", "f_t", 0.0, [&](std::size_t c) { return c < s.ft.size() ? s.ft[c] : 0.0; }, 0.0);
  cellArray(
      "Int32", "cohesive", 0,
      [&](std::size_t c) { return c < s.cohesive.size() ? int(s.cohesive[c]) : 0; }, 0);
  o << "</CellData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t p = 0; p < n; ++p)
    o << p << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t p = 0; p < n; ++p)
    o << p + 1 << "\n";
  o << "</DataArray>\n</Verts>\n<Lines>\n"
    << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < m; ++c)
    o << s.ci[c] << " " << far[c] << "\n";
  o << corner << " " << corner + 1 << " " << corner + 2 << " " << corner + 3 << " " << corner
    << "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < m; ++c)
    o << 2 * (c + 1) << "\n";
  o << 2 * m + 5 << "\n</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  return o.str();
}

std::string revSnapshotCollection(const std::vector<std::pair<double, std::string>>& entries) {
  std::ostringstream o;
  o.precision(12);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [t, file] : entries)
    o << "<DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << file << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  return o.str();
}

} // namespace femxdem::batch
