// The lawn a robot mows: the area where coverage is measured (issue 22, "where the map holds").
//
// For a simulated recording the lawn is the scene's mowable polygon minus its obstacles (trees,
// beds, furniture: every footprint the mower cannot drive over), read from scene.json. For a
// real recording, which has no scene, it is the convex hull of the truth positions in frames.csv:
// the area the recordings know of (positions on one line: their bounding box grown by 0.5 m).
// Units: metres, world frame (x east, y north).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/recording.h"

namespace slowmark {

// An area the robot cannot drive over: a circle (radius > 0) or a rotated rectangle.
struct LawnObstacle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m
  double radius = 0;                                  // m; > 0: a circle
  Eigen::Vector2d half = Eigen::Vector2d::Zero();     // m, rectangle half sizes (radius == 0)
  double yaw = 0;                                     // rad, rectangle orientation
  bool Contains(const Eigen::Vector2d& p_in_world) const;
};

struct Lawn {
  std::vector<Eigen::Vector2d> polygon;  // m, world frame; counter-clockwise or not
  std::vector<LawnObstacle> obstacles;
  std::string source;                    // "scene.json" or "convex hull of the truth positions"

  // Inside the polygon and outside every obstacle.
  bool Drivable(const Eigen::Vector2d& p_in_world) const;
  double PolygonArea() const;  // m^2, without removing the obstacles
  Eigen::Vector2d Min() const;  // bounding box of the polygon, m
  Eigen::Vector2d Max() const;
};

// The lawn of a recording: scene.json's "lawn" and "obstacles" when the file exists (obstacles
// marked "low", a patio the mower avoids but a test grid may cross, are kept out too), else the
// convex hull of the truth positions. Throws Error naming scene.json and the field on a bad
// file, and when the recording has no scene and no truth position.
Lawn ReadLawn(const Recording& recording);

// Convex hull of points (Andrew's monotone chain), counter-clockwise; fewer than 3 distinct
// points give what there is.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);

bool PointInPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p);

}  // namespace slowmark
