#pragma once
// ParaView files: VTK XML PolyData (.vtp, ASCII) and a .pvd collection that
// indexes them by time.
//
// Why hand-written: the formats are a few lines of XML, and the VTK library
// (hundreds of MB, its own build) would become a dependency of the engine for
// that; the files are checked with a real reader in tests/vtk_readback.py.
// ASCII rather than base64 binary: readable and diffable, and written only
// once per cycle. Numbers are written at shortest round-trip precision.
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "geometry/vec.hpp"

namespace sprat {

class CheckpointWriter;
class CheckpointReader;

// One array of cell data: `components` values per cell, cell after cell.
struct VtkCellField {
  std::string name;
  int components = 1;
  std::vector<double> values;
  bool integer = false;  // written as Int32 (flags, ids)
};

// Polygons (one cell each) with their cell data. Points: the vertices, in
// polygon order. Throws IoError when the file cannot be written.
void write_polygons_vtp(const std::string& path, std::span<const std::vector<Vec2>> polygons,
                        std::span<const VtkCellField> fields);

// Line cells between `points` (pairs of indices) with their cell data.
void write_lines_vtp(const std::string& path, std::span<const Vec2> points, std::span<const std::pair<int, int>> lines,
                     std::span<const VtkCellField> fields);

// A .pvd collection, rewritten in full at every add() so it is valid
// whenever the run stops. Files are named relative to the .pvd's folder.
class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  void add(double time, const std::string& file);
  // Checkpoints: the entries. restore() rewrites the file, dropping entries
  // a stopped run added after the checkpoint.
  void save(CheckpointWriter& out) const;
  void restore(CheckpointReader& in);

 private:
  void write() const;
  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace sprat
