#pragma once
// Success heatmaps of the table seen from above: world +x up the image (the far edge at the
// top), +y to the left (the robot's left), metres on both axes.

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace axisbench::io {

struct HeatmapCell {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();  // world xy corner, m
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
  double value = 0.0;  // success rate in [0, 1] (difference maps: [-1, 1])
  int n = 0;           // episodes in the cell; 0 draws the cell grey with no value
};

struct HeatmapRegion {  // a training spawn region, outlined
  std::string name;
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();
};

struct HeatmapSpec {
  std::string title;
  std::vector<HeatmapCell> cells;
  std::vector<HeatmapRegion> regions;
  Eigen::Vector2d base_xy = Eigen::Vector2d::Zero();  // robot base, marked
  bool difference = false;   // values in [-1, 1], a blue-white-red scale
  double pixels_per_metre = 700.0;
};

// Draws the heatmap (cells coloured by value with the value written in, regions outlined, the
// base marked, metre ticks on both axes, a colour bar, the title) and writes it as PNG.
// Throws Error if the file cannot be written, InputError for an empty spec.
void WriteHeatmap(const HeatmapSpec& spec, const std::filesystem::path& png);

}  // namespace axisbench::io
