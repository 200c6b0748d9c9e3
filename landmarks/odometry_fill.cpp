#include "landmarks/odometry_fill.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "core/parallel_for.h"
#include "core/limits.h"
#include "core/error.h"
#include "core/image_crop.h"
#include "core/options.h"
#include "core/progress.h"
#include "landmarks/wall_model.h"

namespace slowmark {

std::string OdometryFillReport::BriefReport() const {
  std::ostringstream out;
  for (size_t k = 0; k < landmarks.size(); ++k) {
    char fit[32];
    std::snprintf(fit, sizeof fit, "%.2f", fit_error_px[k]);
    out << "landmark " << landmarks[k] << ": " << filled[k] << " labels filled through odometry (" << clusters_fitted[k]
        << " of " << clusters[k] << " label clusters fitted, worst fit " << fit << " px RMS)\n";
  }
  return out.str();
}
namespace {

// The landmark: a vertical rectangle in the odometry frame.
struct Rectangle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // m
  double theta = 0;                                  // rad, direction along it
  double width = 0, bottom = 0, top = 0;             // m (bottom, top: heights over the ground)
  Eigen::Matrix<double, 6, 1> Params() const { return {centre.x(), centre.y(), theta, width, bottom, top}; }
  static Rectangle FromParams(const Eigen::Matrix<double, 6, 1>& p) { return {{p[0], p[1]}, p[2], p[3], p[4], p[5]}; }
};

// A camera pose from odometry: camera_from_world and the optical centre (m).
struct CameraPose {
  Eigen::Matrix3d camera_from_world;
  Eigen::Vector3d position;
};

CameraPose PoseOf(const RecordingInfo& info, const Pose2& odom) {
  const Eigen::Matrix3d world_from_robot = Eigen::AngleAxisd(odom.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return {(world_from_robot * info.robot_from_camera).transpose(), {odom.x, odom.y, info.camera_height}};
}

// The rectangle's image box from a pose (nothing when it cannot be imaged).
std::optional<Box> Project(const CameraModel& camera, const CameraPose& pose, const Rectangle& r) {
  if (!(r.width > 0 && r.top > r.bottom)) return std::nullopt;
  TagWall wall;  // the rectangle as a wall region of side 1 m (WallRegionBox projects it)
  const Eigen::Vector3d centre(r.centre.x(), r.centre.y(), 0.5 * (r.bottom + r.top));
  wall.centre = pose.camera_from_world * (centre - pose.position);
  wall.along = pose.camera_from_world * Eigen::Vector3d(std::cos(r.theta), std::sin(r.theta), 0);
  wall.side = 1;
  return WallRegionBox(camera, wall, 0, 0, r.width, r.top - r.bottom);
}

// The upper median (the middle element; of an even count, the higher of the two).
double Median(std::vector<double> x) {
  std::nth_element(x.begin(), x.begin() + long(x.size() / 2), x.end());
  return x[x.size() / 2];
}

// x shifted by whole panorama widths to lie within half a width of `ref`.
double Unwrap(const CameraModel& c, double x, double ref) {
  return c.type == CameraModelType::kPanorama ? x - c.width * std::round((x - ref) / c.width) : x;
}

// One labelled view of a cluster: its pose and label.
struct View {
  CameraPose pose;
  Box box;
};

// Residuals (left, top, right, bottom edges, px) of the rectangle against every view.
std::optional<Eigen::VectorXd> Residuals(const CameraModel& camera, const std::vector<View>& views,
                                         const Rectangle& r) {
  Eigen::VectorXd out(4 * Eigen::Index(views.size()));
  for (size_t i = 0; i < views.size(); ++i) {
    const std::optional<Box> b = Project(camera, views[i].pose, r);
    if (!b) return std::nullopt;
    const Box& l = views[i].box;
    const double x = Unwrap(camera, b->x, l.x);
    out.segment<4>(4 * Eigen::Index(i)) << x - l.x, b->y - l.y, x + b->w - l.x - l.w, b->y + b->h - l.y - l.h;
  }
  return out;
}

// The start: the centre rays intersected in the ground plane, heights and width from the boxes'
// angles at that distance, the rectangle across the mean line of sight. Nothing when the rays
// spread less than min_parallax (the intersection is then ill-conditioned).
std::optional<Rectangle> Start(const CameraModel& camera, const std::vector<View>& views, double min_parallax) {
  Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> dirs;
  for (const View& v : views) {
    const Eigen::Vector3d ray = v.pose.camera_from_world.transpose() *
                                camera.Unproject({v.box.CenterX(), v.box.CenterY()});
    const Eigen::Vector2d d = ray.head<2>().normalized();
    const Eigen::Matrix2d p = Eigen::Matrix2d::Identity() - d * d.transpose();
    a += p;
    b += p * v.pose.position.head<2>();
    dirs.push_back(d);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(a / double(views.size()));
  if (!(eig.eigenvalues()[0] >= min_parallax * min_parallax)) return std::nullopt;
  Rectangle r;
  r.centre = a.ldlt().solve(b);
  std::vector<double> tops, bottoms, widths;
  Eigen::Vector2d sight = Eigen::Vector2d::Zero();
  for (const View& v : views) {
    const Eigen::Vector2d to = r.centre - v.pose.position.head<2>();
    const double dist = to.norm();
    sight += to / dist;
    const Eigen::Matrix3d world_from_camera = v.pose.camera_from_world.transpose();
    const auto height_at = [&](double row) {
      const Eigen::Vector3d ray = world_from_camera * camera.Unproject({v.box.CenterX(), row});
      return v.pose.position.z() + dist * ray.z() / ray.head<2>().norm();
    };
    tops.push_back(height_at(v.box.y));
    bottoms.push_back(height_at(v.box.y + v.box.h));
    const Eigen::Vector3d left = camera.Unproject({v.box.x, v.box.CenterY()});
    const Eigen::Vector3d right = camera.Unproject({v.box.x + v.box.w, v.box.CenterY()});
    widths.push_back(dist * std::atan2(left.cross(right).norm(), left.dot(right)));
  }
  r.top = Median(tops);
  r.bottom = Median(bottoms);
  r.width = Median(widths);
  r.theta = std::atan2(sight.y(), sight.x()) + 0.5 * kPi;
  return r;
}

// Gauss-Newton (numeric Jacobian, step halving) on the rectangle; returns it and its RMS
// edge error (px).
std::pair<Rectangle, double> Fit(const CameraModel& camera, const std::vector<View>& views, Rectangle r) {
  std::optional<Eigen::VectorXd> res = Residuals(camera, views, r);
  if (!res) return {r, HUGE_VAL};
  for (int it = 0; it < 30; ++it) {
    const Eigen::Matrix<double, 6, 1> p = r.Params();
    Eigen::MatrixXd jac(res->size(), 6);
    bool ok = true;
    for (int k = 0; k < 6 && ok; ++k) {
      Eigen::Matrix<double, 6, 1> q = p;
      const double step = k == 2 ? 1e-5 : 1e-5 * std::max(1.0, std::abs(p[k]));
      q[k] += step;
      const std::optional<Eigen::VectorXd> rq = Residuals(camera, views, Rectangle::FromParams(q));
      ok = rq.has_value();
      if (ok) jac.col(k) = (*rq - *res) / step;
    }
    if (!ok) break;
    const Eigen::Matrix<double, 6, 1> delta = jac.colPivHouseholderQr().solve(-*res);
    bool improved = false;
    double t = 1;
    for (int h = 0; h < 10 && !improved; ++h, t *= 0.5) {
      const Rectangle q = Rectangle::FromParams(p + t * delta);
      const std::optional<Eigen::VectorXd> rq = Residuals(camera, views, q);
      if (rq && rq->squaredNorm() < res->squaredNorm()) r = q, res = rq, improved = true;
    }
    if (!improved || t * delta.norm() < 1e-7) break;
  }
  return {r, std::sqrt(res->squaredNorm() / double(res->size()))};
}

// A label cluster with its fitted rectangle.
struct Cluster {
  int landmark = 0;
  std::vector<size_t> label_indices;  // into the labels
  Rectangle rect;
  Eigen::Vector2d front = Eigen::Vector2d::Zero();  // unit normal towards the labelled views
  bool fitted = false;
  double error_px = 0;
};

// A walk: from a labelled frame outwards in one direction.
struct Walk {
  const Cluster* cluster = nullptr;
  size_t label = 0;  // the source label (index into the labels)
  int direction = 1;
};

struct Fill {
  LabelRow row;
  double ncc = 0;
};

class OdometryFiller {
 public:
  OdometryFiller(const Recording& rec, const std::vector<LabelRow>& labels, const OdometryFillOptions& o)
      : rec_(rec), labels_(labels), o_(o), panorama_(rec.info.camera.type == CameraModelType::kPanorama) {
    for (size_t i = 0; i < rec.frames.size(); ++i) index_of_[rec.frames[i].frame] = i;
    for (size_t i = 0; i < labels.size(); ++i) {
      const auto it = index_of_.find(labels[i].frame);
      if (it == index_of_.end())
        throw Error("odometry fill: labels name frame " + std::to_string(labels[i].frame) +
                    ", which the recording " + rec.dir.string() + " does not have");
      labelled_.insert({labels[i].landmark, it->second});
    }
  }

  std::vector<Cluster> MakeClusters() const {
    std::map<int, std::vector<size_t>> by_landmark;
    for (size_t i = 0; i < labels_.size(); ++i) by_landmark[labels_[i].landmark].push_back(i);
    std::vector<Cluster> out;
    for (const auto& [id, rows] : by_landmark) {
      std::vector<size_t> sorted = rows;
      std::sort(sorted.begin(), sorted.end(), [&](size_t a, size_t b) { return Index(a) < Index(b); });
      for (size_t k = 0; k < sorted.size(); ++k) {
        if (k == 0 || Index(sorted[k]) - Index(sorted[k - 1]) >= size_t(o_.cluster_gap)) {
          out.emplace_back();
          out.back().landmark = id;
        }
        out.back().label_indices.push_back(sorted[k]);
      }
    }
    return out;
  }

  // The cluster fitted; where its fit misses the labels (odometry drifts over a long cluster),
  // each half of its frame span fitted instead, recursively.
  std::vector<Cluster> FitOrSplit(Cluster c) const {
    if (FitCluster(&c) || c.label_indices.size() < 2 * size_t(o_.min_cluster_labels)) return {c};
    const size_t middle = (Index(c.label_indices.front()) + Index(c.label_indices.back())) / 2;
    Cluster halves[2];
    halves[0].landmark = halves[1].landmark = c.landmark;
    for (size_t i : c.label_indices) halves[Index(i) > middle].label_indices.push_back(i);
    std::vector<Cluster> out;
    for (Cluster& h : halves)
      for (Cluster& k : FitOrSplit(std::move(h))) out.push_back(std::move(k));
    return out;
  }

  // Fits a rectangle to the cluster; false when the fit misses the labels by more than
  // max_fit_error (the cluster then stays unfitted; also unfitted without enough labels or
  // parallax, where splitting would not help: true).
  bool FitCluster(Cluster* c) const {
    if (int(c->label_indices.size()) < o_.min_cluster_labels) return true;
    std::vector<View> views;
    std::vector<double> heights;
    Eigen::Vector2d mean_position = Eigen::Vector2d::Zero();
    for (size_t i : c->label_indices) {
      views.push_back({PoseAt(Index(i)), labels_[i].box});
      heights.push_back(labels_[i].box.h);
      mean_position += views.back().pose.position.head<2>() / double(c->label_indices.size());
    }
    const std::optional<Rectangle> start = Start(rec_.info.camera, views, o_.min_parallax);
    if (!start) return true;
    const auto [rect, error] = Fit(rec_.info.camera, views, *start);
    c->error_px = error;
    if (!(error <= o_.max_fit_error * Median(heights))) return false;
    c->rect = rect;
    const Eigen::Vector2d normal(-std::sin(rect.theta), std::cos(rect.theta));
    c->front = normal.dot(mean_position - rect.centre) >= 0 ? normal : Eigen::Vector2d(-normal);
    c->fitted = true;
    return true;
  }

  // The walks of a fitted cluster: from each label whose neighbour in that direction is unlabelled.
  std::vector<Walk> WalksOf(const Cluster& c) const {
    std::vector<Walk> out;
    for (size_t i : c.label_indices)
      for (int dir : {1, -1}) {
        const long next = long(Index(i)) + dir;
        if (next >= 0 && next < long(rec_.frames.size()) && !labelled_.count({c.landmark, size_t(next)}))
          out.push_back({&c, i, dir});
      }
    return out;
  }

  std::vector<Fill> RunWalk(const Walk& w) const {
    const LabelRow& source = labels_[w.label];
    const cv::Mat source_image = rec_.LoadImage(Index(w.label));
    const cv::Mat patch = Patch(source_image, source.box);  // the appearance matched
    std::vector<Fill> out;
    double dx = 0, dy = 0;  // the last match's offset from the prediction
    int misses = 0;
    for (long step = 1; step <= o_.max_frames && misses < o_.max_misses; ++step) {
      const long index = long(Index(w.label)) + w.direction * step;
      if (index < 0 || index >= long(rec_.frames.size()) || labelled_.count({source.landmark, size_t(index)})) break;
      const CameraPose pose = PoseAt(size_t(index));
      if (w.cluster->front.dot(pose.position.head<2>() - w.cluster->rect.centre) <= 0) break;  // behind its plane
      std::optional<Box> predicted = Project(rec_.info.camera, pose, w.cluster->rect);
      if (!predicted || predicted->h < o_.min_box_side || predicted->w < o_.min_box_side) break;
      predicted->x += dx;
      predicted->y += dy;
      if (predicted->y < 0 || predicted->y + predicted->h > rec_.info.camera.height) break;
      const cv::Mat image = rec_.LoadImage(size_t(index));
      const std::optional<Fill> fill = Match(patch, image, *predicted);
      if (!fill) {
        ++misses;
        continue;
      }
      misses = 0;
      dx += fill->row.box.x - predicted->x;
      dy += fill->row.box.y - predicted->y;
      out.push_back(*fill);
      out.back().row.frame = rec_.frames[size_t(index)].frame;
      out.back().row.landmark = source.landmark;
    }
    return out;
  }

 private:
  size_t Index(size_t label) const { return index_of_.at(labels_[label].frame); }
  CameraPose PoseAt(size_t index) const { return PoseOf(rec_.info, *rec_.frames[index].odom); }
  Box Grown(const Box& b) const {
    return {b.CenterX() - 0.5 * o_.context * b.w, b.CenterY() - 0.5 * o_.context * b.h, o_.context * b.w,
            o_.context * b.h};
  }

  // The image around a box (with context).
  // Sub-pixel (bilinear), so that a box's fraction of a pixel is kept.
  cv::Mat Patch(const cv::Mat& image, const Box& box) const {
    const Box g = Grown(box);
    const int x0 = int(std::floor(g.x)) - 2, y0 = int(std::floor(g.y)) - 2;
    const int w = std::max(1, int(std::lround(g.w))), h = std::max(1, int(std::lround(g.h)));
    const cv::Mat around = CropWrapped(image, x0, y0, w + 5, h + 5, panorama_);
    cv::Mat patch;
    cv::getRectSubPix(around, cv::Size(w, h), cv::Point2f(float(g.CenterX() - x0), float(g.CenterY() - y0)), patch);
    return patch;
  }

  // The peak's offset from its pixel by a parabola through it and its neighbours (-0.5..0.5).
  static double SubPixel(double left, double centre, double right) {
    const double den = left - 2 * centre + right;
    return den < 0 ? std::clamp(0.5 * (left - right) / den, -0.5, 0.5) : 0.0;
  }

  // The patch resized to the predicted box (with context) and searched around it.
  std::optional<Fill> Match(const cv::Mat& source_patch, const cv::Mat& image, const Box& predicted) const {
    const Box t = Grown(predicted);
    const int tw = std::max(3, int(std::lround(t.w))), th = std::max(3, int(std::lround(t.h)));
    const int mx = int(std::lround(o_.search * predicted.w)) + 3, my = int(std::lround(o_.search * predicted.h)) + 3;
    const int x0 = int(std::lround(t.x)) - mx, y0 = int(std::lround(t.y)) - my;
    cv::Mat templ, scores;
    cv::resize(source_patch, templ, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
    const cv::Mat region = CropWrapped(image, x0, y0, tw + 2 * mx, th + 2 * my, panorama_);
    cv::matchTemplate(region, templ, scores, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(scores, nullptr, &best, nullptr, &at);
    if (!(best >= o_.min_ncc)) return std::nullopt;
    Fill f;
    f.ncc = best;
    f.row.box = predicted;
    const auto score = [&](int y, int x) { return double(scores.at<float>(y, x)); };
    const double sx = at.x > 0 && at.x + 1 < scores.cols
                          ? SubPixel(score(at.y, at.x - 1), best, score(at.y, at.x + 1)) : 0.0;
    const double sy = at.y > 0 && at.y + 1 < scores.rows
                          ? SubPixel(score(at.y - 1, at.x), best, score(at.y + 1, at.x)) : 0.0;
    // The template's first pixel sits at (x0, y0) + peak, its centre (tw - 1) / 2 further (pixel centres
    // are whole numbers).
    f.row.box.x += x0 + at.x + sx + 0.5 * (tw - 1) - t.CenterX();
    f.row.box.y += y0 + at.y + sy + 0.5 * (th - 1) - t.CenterY();
    if (panorama_) f.row.box.x -= rec_.info.camera.width * std::floor(f.row.box.x / rec_.info.camera.width);
    f.row.source = AnchorSource::kOdometry;
    return f;
  }

  const Recording& rec_;
  const std::vector<LabelRow>& labels_;
  const OdometryFillOptions& o_;
  const bool panorama_;
  std::map<long, size_t> index_of_;
  std::set<std::pair<int, size_t>> labelled_;  // (landmark, recording index)
};

}  // namespace

void OdometryFillOptions::Check() const {
  CheckOption(max_frames >= 1 && max_frames <= kMaxFrames, "OdometryFillOptions", "max_frames",
              "must be 1..1000000", max_frames);
  CheckOption(cluster_gap >= 1 && cluster_gap <= kMaxFrames, "OdometryFillOptions", "cluster_gap",
              "must be 1..1000000", cluster_gap);
  CheckOption(min_cluster_labels >= 2 && min_cluster_labels <= kMaxFrames, "OdometryFillOptions", "min_cluster_labels",
              "must be 2..1000000", min_cluster_labels);
  CheckOption(min_parallax > 0 && min_parallax < 1, "OdometryFillOptions", "min_parallax", "must be in (0, 1) rad",
              min_parallax);
  CheckOption(max_fit_error > 0, "OdometryFillOptions", "max_fit_error", "must be > 0", max_fit_error);
  CheckOption(min_box_side >= 3, "OdometryFillOptions", "min_box_side", "must be >= 3 px", min_box_side);
  CheckOption(context >= 1 && context <= 3, "OdometryFillOptions", "context", "must be in [1, 3]", context);
  CheckOption(min_ncc > 0 && min_ncc < 1, "OdometryFillOptions", "min_ncc", "must be in (0, 1)", min_ncc);
  CheckOption(search > 0 && search <= 2, "OdometryFillOptions", "search", "must be in (0, 2]", search);
  CheckOption(max_misses >= 1 && max_misses <= kMaxFrames, "OdometryFillOptions", "max_misses",
              "must be 1..1000000", max_misses);
  CheckOption(threads >= 0 && threads <= kMaxThreads, "OdometryFillOptions", "threads", "must be 0..1024", threads);
}

std::vector<LabelRow> FillLabelsByOdometry(const Recording& recording, const std::vector<LabelRow>& labels,
                                           const OdometryFillOptions& options, OdometryFillReport* report) {
  options.Check();
  if (!recording.has_odometry)
    throw Error("odometry fill: the recording " + recording.dir.string() + " has no odometry (frames.csv odom_*)");
  const OdometryFiller filler(recording, labels, options);
  const std::vector<Cluster> found = filler.MakeClusters();
  std::vector<std::vector<Cluster>> pieces(found.size());
  ParallelFor(int(found.size()), options.threads,
                [&](int k) { pieces[size_t(k)] = filler.FitOrSplit(found[size_t(k)]); });
  std::vector<Cluster> clusters;
  for (std::vector<Cluster>& p : pieces) clusters.insert(clusters.end(), p.begin(), p.end());
  std::vector<Walk> walks;
  for (const Cluster& c : clusters)
    if (c.fitted) {
      const std::vector<Walk> w = filler.WalksOf(c);
      walks.insert(walks.end(), w.begin(), w.end());
    }
  std::map<std::pair<long, int>, Fill> best;  // (frame, landmark)
  std::mutex mutex;
  ProgressOptions po = DefaultProgressOptions();
  Progress progress("odometry fill", long(walks.size()), po);
  ParallelFor(int(walks.size()), options.threads, [&](int k) {
    const std::vector<Fill> fills = filler.RunWalk(walks[size_t(k)]);
    std::lock_guard<std::mutex> lock(mutex);
    for (const Fill& f : fills) {
      auto [it, inserted] = best.insert({{f.row.frame, f.row.landmark}, f});
      if (!inserted && f.ncc > it->second.ncc) it->second = f;
    }
    progress.Advance();
  });
  progress.Finish();
  std::vector<LabelRow> out = labels;
  OdometryFillReport r;
  std::map<int, size_t> slot;
  for (const Cluster& c : clusters) {
    if (!slot.count(c.landmark)) {
      slot[c.landmark] = r.landmarks.size();
      r.landmarks.push_back(c.landmark);
      r.clusters.push_back(0), r.clusters_fitted.push_back(0), r.fit_error_px.push_back(0), r.filled.push_back(0);
    }
    const size_t s = slot[c.landmark];
    ++r.clusters[s];
    if (c.fitted) ++r.clusters_fitted[s], r.fit_error_px[s] = std::max(r.fit_error_px[s], c.error_px);
  }
  for (const auto& [key, f] : best) {
    out.push_back(f.row);
    ++r.filled[slot[key.second]];
  }
  std::sort(out.begin(), out.end(), [](const LabelRow& a, const LabelRow& b) {
    return a.frame != b.frame ? a.frame < b.frame : a.landmark < b.landmark;
  });
  if (report) *report = r;
  return out;
}

}  // namespace slowmark
