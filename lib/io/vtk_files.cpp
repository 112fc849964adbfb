#include "io/vtk_files.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include "io/checkpoint.hpp"
#include "io/csv.hpp"

namespace sprat {

namespace {

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw IoError(path + ": cannot write: " + std::strerror(errno));
  f << text;
  f.close();
  if (!f) throw IoError(path + ": write failed: " + std::strerror(errno));
}

// VTK's ASCII reader takes no "nan"/"inf": a non-finite value is written as 0
// (the CSV files carry the same values and say so).
double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

void append_points(std::string& o, std::span<const Vec2> points) {
  o += "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec2& p : points) fmt::format_to(std::back_inserter(o), "{} {} 0\n", finite_or_zero(p.x()), finite_or_zero(p.y()));
  o += "        </DataArray>\n      </Points>\n";
}

void append_cell_data(std::string& o, std::span<const VtkCellField> fields) {
  o += "      <CellData>\n";
  for (const VtkCellField& f : fields) {
    fmt::format_to(std::back_inserter(o), "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
                   f.integer ? "Int32" : "Float64", f.name, f.components);
    for (std::size_t k = 0; k < f.values.size(); ++k) {
      if (f.integer) fmt::format_to(std::back_inserter(o), "{}", static_cast<long>(std::lround(f.values[k])));
      else fmt::format_to(std::back_inserter(o), "{}", finite_or_zero(f.values[k]));
      o += (k + 1) % static_cast<std::size_t>(f.components) == 0 ? '\n' : ' ';
    }
    o += "        </DataArray>\n";
  }
  o += "      </CellData>\n";
}

// connectivity + offsets of a cell block (<Polys> or <Lines>).
void append_cells(std::string& o, const char* tag, const std::vector<int>& connectivity, const std::vector<int>& offsets) {
  fmt::format_to(std::back_inserter(o), "      <{}>\n        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n", tag);
  for (int c : connectivity) fmt::format_to(std::back_inserter(o), "{} ", c);
  o += "\n        </DataArray>\n        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (int c : offsets) fmt::format_to(std::back_inserter(o), "{} ", c);
  fmt::format_to(std::back_inserter(o), "\n        </DataArray>\n      </{}>\n", tag);
}

const char* kHeader = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n";
const char* kFooter = "    </Piece>\n  </PolyData>\n</VTKFile>\n";

}  // namespace

void write_polygons_vtp(const std::string& path, std::span<const std::vector<Vec2>> polygons,
                        std::span<const VtkCellField> fields) {
  std::vector<Vec2> points;
  std::vector<int> connectivity, offsets;
  for (const auto& poly : polygons) {
    for (const Vec2& v : poly) {
      connectivity.push_back(static_cast<int>(points.size()));
      points.push_back(v);
    }
    offsets.push_back(static_cast<int>(points.size()));
  }
  std::string o = kHeader;
  fmt::format_to(std::back_inserter(o), "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
                 points.size(), polygons.size());
  append_points(o, points);
  append_cell_data(o, fields);
  append_cells(o, "Polys", connectivity, offsets);
  o += kFooter;
  write_file(path, o);
}

void write_lines_vtp(const std::string& path, std::span<const Vec2> points, std::span<const std::pair<int, int>> lines,
                     std::span<const VtkCellField> fields) {
  std::vector<int> connectivity, offsets;
  for (const auto& [a, b] : lines) {
    connectivity.push_back(a);
    connectivity.push_back(b);
    offsets.push_back(static_cast<int>(connectivity.size()));
  }
  std::string o = kHeader;
  fmt::format_to(std::back_inserter(o), "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                 points.size(), lines.size());
  append_points(o, points);
  append_cell_data(o, fields);
  append_cells(o, "Lines", connectivity, offsets);
  o += kFooter;
  write_file(path, o);
}

void PvdCollection::add(double time, const std::string& file) {
  entries_.emplace_back(time, file);
  write();
}

void PvdCollection::save(CheckpointWriter& out) const {
  out.put<std::uint64_t>(entries_.size());
  for (const auto& [t, f] : entries_) {
    out.put(t);
    out.put(f);
  }
}

void PvdCollection::restore(CheckpointReader& in) {
  entries_.resize(in.get<std::uint64_t>());
  for (auto& [t, f] : entries_) {
    in.get(t);
    in.get(f);
  }
  write();
}

void PvdCollection::write() const {
  std::string o = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (const auto& [t, f] : entries_)
    fmt::format_to(std::back_inserter(o), "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, f);
  o += "  </Collection>\n</VTKFile>\n";
  write_file(path_, o);
}

}  // namespace sprat
