#include "apnav/pictures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "apnav/error.hpp"
#include "apnav/mapping/voxel_map.hpp"
#include "apnav/world.hpp"
#include "apnav/sim/types.hpp"

namespace apnav {
namespace {

void save(const cv::Mat& img, const std::filesystem::path& file) {
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  if (!cv::imwrite(file.string(), img)) throw Error(file.string() + ": cannot write the picture");
}

cv::Vec3b cell_colour(std::uint8_t s) {
  switch (s) {
    case LocalGrid::kFree: return {255, 255, 255};
    case LocalGrid::kOccupied: return {0, 0, 0};
    default: return {150, 150, 150};
  }
}

}  // namespace

namespace {

// The depth image in colour at twice its size (turbo, near warm; invalid black; no return white).
cv::Mat depth_mat(const DepthFrame& f) {
  cv::Mat grey(f.height, f.width, CV_8UC1);
  cv::Mat mask_invalid(f.height, f.width, CV_8UC1, cv::Scalar(0));
  cv::Mat mask_far(f.height, f.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const float z = f.metres[static_cast<std::size_t>(v * f.width + u)];
      grey.at<std::uint8_t>(v, u) = std::isfinite(z) ? static_cast<std::uint8_t>(255.0f * std::clamp(1.0f - z / f.max_range, 0.0f, 1.0f)) : 0;
      if (std::isnan(z)) mask_invalid.at<std::uint8_t>(v, u) = 255;
      else if (!std::isfinite(z)) mask_far.at<std::uint8_t>(v, u) = 255;
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), mask_invalid);
  colour.setTo(cv::Scalar(255, 255, 255), mask_far);
  cv::Mat big;
  cv::resize(colour, big, cv::Size(), 2.0, 2.0, cv::INTER_NEAREST);
  return big;
}

// The 21 z-slices of the local grid, 7 per row, `px` pixels per cell.
cv::Mat grid_mat(const LocalGrid& g, int px) {
  constexpr int S = LocalGrid::kSide, gap = 4, cols = 7;
  const int rows = (S + cols - 1) / cols;
  cv::Mat img(rows * (S * px + gap) + gap, cols * (S * px + gap) + gap, CV_8UC3, cv::Scalar(60, 60, 60));
  for (int k = 0; k < S; ++k) {
    const int ox = gap + (k % cols) * (S * px + gap), oy = gap + (k / cols) * (S * px + gap);
    for (int i = 0; i < S; ++i)
      for (int j = 0; j < S; ++j) {
        // Grid x up the picture, grid y to the left (as seen from above).
        const int r = oy + (S - 1 - i) * px, c = ox + (S - 1 - j) * px;
        img(cv::Rect(c, r, px, px)).setTo(cell_colour(g.at(i, j, k)));
      }
    if (k == LocalGrid::kCenter) {
      const int r = oy + (S - 1 - LocalGrid::kCenter) * px, c = ox + (S - 1 - LocalGrid::kCenter) * px;
      cv::rectangle(img, cv::Rect(c, r, px, px), cv::Scalar(0, 0, 255), 2);
    }
  }
  return img;
}

}  // namespace

void write_depth_png(const DepthFrame& f, const std::filesystem::path& file) { save(depth_mat(f), file); }

void write_grid_png(const LocalGrid& g, const std::filesystem::path& file) { save(grid_mat(g, 8), file); }

void write_topdown_png(const RollingVoxelMap& map, const World& world, const VehicleState& v, double camera_heading,
                       const Vec3& goal, const std::filesystem::path& file) {
  const int S = map.side(), px = 8;
  const double res = map.resolution();
  const Eigen::Vector3i c0 = map.cell_of(v.position) - Eigen::Vector3i(S / 2, S / 2, 0);
  const int zr = static_cast<int>(std::lround(1.0 / res));
  cv::Mat img(S * px, S * px, CV_8UC3);
  // Picture row r <-> world y decreasing (north up), column c <-> world x increasing.
  for (int a = 0; a < S; ++a)
    for (int b = 0; b < S; ++b) {
      std::uint8_t best = LocalGrid::kUnknown;
      for (int dz = -zr; dz <= zr && best != LocalGrid::kOccupied; ++dz) {
        const std::uint8_t s = map.state(Eigen::Vector3i(c0.x() + a, c0.y() + b, map.cell_of(v.position).z() + dz));
        if (s == LocalGrid::kOccupied || (s == LocalGrid::kFree && best == LocalGrid::kUnknown)) best = s;
      }
      img(cv::Rect(a * px, (S - 1 - b) * px, px, px)).setTo(cell_colour(best));
    }
  auto to_px = [&](const Vec3& p) {
    return cv::Point(static_cast<int>((p.x() / res - c0.x()) * px), static_cast<int>((S - (p.y() / res - c0.y())) * px));
  };
  for (const auto& o : world.objects()) {
    if (o.shape != WorldObject::Shape::kBox) continue;
    const Vec3 h = 0.5 * o.size;
    std::vector<cv::Point> pts;
    for (const Vec3& corner : {Vec3(-h.x(), -h.y(), 0), Vec3(h.x(), -h.y(), 0), Vec3(h.x(), h.y(), 0), Vec3(-h.x(), h.y(), 0)})
      pts.push_back(to_px(o.T_W_O * corner));
    cv::polylines(img, pts, true, cv::Scalar(255, 120, 0), 1);
  }
  const cv::Point rp = to_px(v.position);
  const double yaw = yaw_of(v.attitude);
  cv::circle(img, rp, 6, cv::Scalar(0, 0, 255), -1);
  cv::line(img, rp, to_px(v.position + 0.8 * Vec3(std::cos(yaw), std::sin(yaw), 0)), cv::Scalar(0, 0, 255), 2);
  cv::line(img, rp, to_px(v.position + 1.2 * Vec3(std::cos(camera_heading), std::sin(camera_heading), 0)),
           cv::Scalar(0, 200, 0), 2);
  const Vec3 to_goal = goal - v.position;
  if (to_goal.head<2>().norm() > 1e-6)
    cv::arrowedLine(img, rp, to_px(v.position + 1.5 * Vec3(to_goal.x(), to_goal.y(), 0).normalized()),
                    cv::Scalar(255, 0, 255), 2);
  save(img, file);
}

namespace {

// The top-down episode picture (write_episode_png); with `frustum_half` > 0, the camera's horizontal
// field of view at the trajectory's last sample (3 m long).
cv::Mat episode_mat(const World& world, const EpisodeLayout& layout, const ObservationGrid* observed,
                    const std::vector<TrajectorySample>& traj, bool crashed, double success_radius,
                    const std::string& title, double frustum_half) {
  const Eigen::AlignedBox3d& b = layout.bounds;
  const double margin = 0.5;
  const double wx = b.sizes().x() + 2 * margin, wy = b.sizes().y() + 2 * margin;
  const double scale = 900.0 / std::max(wx, wy);  // pixels per metre
  const int W = static_cast<int>(wx * scale), H = static_cast<int>(wy * scale) + 30;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](const Vec3& p) {
    return cv::Point(static_cast<int>((p.x() - b.min().x() + margin) * scale),
                     30 + static_cast<int>((b.max().y() + margin - p.y()) * scale));
  };
  // Observed ground truth: share of each column's voxels seen.
  if (observed != nullptr) {
    const auto& d = observed->dims();
    const double r = observed->resolution();
    for (int x = 0; x < d.x(); ++x)
      for (int y = 0; y < d.y(); ++y) {
        int n = 0;
        for (int z = 0; z < d.z(); ++z) n += observed->is_observed({x, y, z}) ? 1 : 0;
        if (n == 0) continue;
        const double f = static_cast<double>(n) / d.z();
        const Vec3 lo = observed->origin() + Vec3(x * r, (y + 1) * r, 0), hi = observed->origin() + Vec3((x + 1) * r, y * r, 0);
        const cv::Vec3b c(static_cast<unsigned char>(255 - 120 * f), 255, static_cast<unsigned char>(255 - 120 * f));
        cv::rectangle(img, px(lo), px(hi), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
      }
  }
  // Obstacles in the flight band.
  double zlo = layout.start.z(), zhi = layout.start.z();
  for (const auto& s : traj) {
    zlo = std::min(zlo, s.position.z());
    zhi = std::max(zhi, s.position.z());
  }
  zlo -= 0.5;
  zhi += 0.5;
  const cv::Scalar obstacle(90, 90, 90);
  for (const auto& o : world.objects()) {
    if (o.cls == ObjectClass::kWall) continue;
    const auto wb = o.world_bounds();
    if (wb.max().z() < zlo || wb.min().z() > zhi) continue;
    if (o.shape == WorldObject::Shape::kMesh) {
      for (const auto& t : o.mesh->triangles) {
        std::vector<cv::Point> pts;
        double tz_lo = 1e9, tz_hi = -1e9;
        for (int k = 0; k < 3; ++k) {
          const Vec3 p = o.T_W_O * o.mesh->vertices[static_cast<std::size_t>(t[k])].cast<double>();
          tz_lo = std::min(tz_lo, p.z());
          tz_hi = std::max(tz_hi, p.z());
          pts.push_back(px(p));
        }
        // Floors, roofs and walls: only what stands inside the band.
        if (tz_hi < zlo || tz_lo > zhi || (tz_hi - tz_lo < 0.05 && (tz_lo < zlo + 0.1 || tz_hi > zhi - 0.1))) continue;
        cv::fillConvexPoly(img, pts, obstacle);
      }
      continue;
    }
    const Vec3 h = 0.5 * o.size;
    std::vector<cv::Point> pts;
    for (const Vec3& c : {Vec3(-h.x(), -h.y(), 0), Vec3(h.x(), -h.y(), 0), Vec3(h.x(), h.y(), 0), Vec3(-h.x(), h.y(), 0)})
      pts.push_back(px(o.T_W_O * c));
    std::vector<cv::Point> hull;
    std::vector<cv::Point> all;
    for (const Vec3& c : {Vec3(-h.x(), -h.y(), -h.z()), Vec3(h.x(), -h.y(), -h.z()), Vec3(h.x(), h.y(), -h.z()),
                          Vec3(-h.x(), h.y(), -h.z()), Vec3(-h.x(), -h.y(), h.z()), Vec3(h.x(), -h.y(), h.z()),
                          Vec3(h.x(), h.y(), h.z()), Vec3(-h.x(), h.y(), h.z())})
      all.push_back(px(o.T_W_O * c));
    cv::convexHull(all, hull);
    cv::fillConvexPoly(img, hull, obstacle);
  }
  cv::rectangle(img, px(Vec3(b.min().x(), b.max().y(), 0)), px(Vec3(b.max().x(), b.min().y(), 0)), cv::Scalar(0, 0, 0), 2);
  // Trajectory and camera headings.
  for (std::size_t i = 1; i < traj.size(); ++i)
    cv::line(img, px(traj[i - 1].position), px(traj[i].position), cv::Scalar(200, 80, 0), 2);
  for (std::size_t i = 0; i < traj.size(); i += 5) {
    const Vec3& p = traj[i].position;
    const Vec3 q = p + 0.6 * Vec3(std::cos(traj[i].camera_heading), std::sin(traj[i].camera_heading), 0);
    cv::arrowedLine(img, px(p), px(q), cv::Scalar(0, 130, 0), 1, cv::LINE_AA, 0, 0.3);
  }
  cv::circle(img, px(layout.start), 7, cv::Scalar(0, 170, 0), cv::FILLED);
  cv::circle(img, px(layout.goal), 7, cv::Scalar(0, 0, 220), cv::FILLED);
  cv::circle(img, px(layout.goal), static_cast<int>(success_radius * scale), cv::Scalar(0, 0, 220), 1);
  if (crashed && !traj.empty()) {
    const cv::Point c = px(traj.back().position);
    cv::line(img, c + cv::Point(-9, -9), c + cv::Point(9, 9), cv::Scalar(0, 0, 255), 3);
    cv::line(img, c + cv::Point(-9, 9), c + cv::Point(9, -9), cv::Scalar(0, 0, 255), 3);
  }
  if (frustum_half > 0 && !traj.empty()) {
    const Vec3& p = traj.back().position;
    const double h = traj.back().camera_heading;
    for (double a : {h - frustum_half, h + frustum_half})
      cv::line(img, px(p), px(p + 3.0 * Vec3(std::cos(a), std::sin(a), 0)), cv::Scalar(0, 160, 230), 2, cv::LINE_AA);
    cv::circle(img, px(p), 5, cv::Scalar(200, 80, 0), cv::FILLED);
  }
  cv::putText(img, title, cv::Point(8, 21), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

}  // namespace

void write_episode_png(const World& world, const EpisodeLayout& layout, const ObservationGrid* observed,
                       const std::vector<TrajectorySample>& traj, bool crashed, double success_radius,
                       const std::string& title, const std::filesystem::path& file) {
  save(episode_mat(world, layout, observed, traj, crashed, success_radius, title, 0.0), file);
}

// ---------------------------------------------------------------- EpisodeVideo
struct EpisodeVideo::Impl {
  cv::VideoWriter writer;
  std::filesystem::path file;
};

EpisodeVideo::EpisodeVideo(const std::filesystem::path& file, double fps) : impl_(std::make_unique<Impl>()) {
  impl_->file = file;
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  if (!impl_->writer.open(file.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(kWidth, kHeight)))
    throw Error(file.string() + ": cannot open a video writer (OpenCV's FFmpeg backend, mp4v)");
}

EpisodeVideo::~EpisodeVideo() = default;

void EpisodeVideo::add(const World& world, const EpisodeLayout& layout, const Perception& perception,
                       const std::vector<TrajectorySample>& trajectory, double success_radius, const std::string& title) {
  cv::Mat frame(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const DepthFrame& d = perception.depth;
  const double half = d.fx > 0 ? std::atan(0.5 * d.width / d.fx) : 0.0;
  // Left: the top-down view, letterboxed into 640 x 480.
  const cv::Mat top = episode_mat(world, layout, perception.observed, trajectory, false, success_radius, title, half);
  const double k = std::min(640.0 / top.cols, 480.0 / top.rows);
  cv::Mat small;
  cv::resize(top, small, cv::Size(), k, k, cv::INTER_AREA);
  small.copyTo(frame(cv::Rect(0, 0, small.cols, small.rows)));
  // Right: the depth image (480 wide) over the local grid's slices.
  if (!d.metres.empty()) {
    cv::Mat depth;
    const cv::Mat big = depth_mat(d);
    cv::resize(big, depth, cv::Size(480, std::min(270, static_cast<int>(480.0 * big.rows / big.cols))), 0, 0, cv::INTER_NEAREST);
    depth.copyTo(frame(cv::Rect(640, 0, depth.cols, depth.rows)));
  }
  if (perception.has_local_grid) {
    const cv::Mat grid = grid_mat(perception.local_grid, 3);
    grid.copyTo(frame(cv::Rect(640, kHeight - grid.rows, std::min(grid.cols, 480), grid.rows)));
  }
  impl_->writer.write(frame);
}

void EpisodeVideo::close() { impl_->writer.release(); }

}  // namespace apnav

namespace apnav {

void write_curves_png(const std::vector<CurvePanel>& panels, const std::string& x_label, const std::filesystem::path& file) {
  constexpr int kW = 520, kH = 300, kLeft = 70, kRight = 16, kTop = 30, kBottom = 44;
  const int cols = panels.size() > 1 ? 2 : 1;
  const int rows = static_cast<int>((panels.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
  cv::Mat img(std::max(1, rows) * kH, cols * kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const CurvePanel& panel = panels[p];
    const int ox = static_cast<int>(p % static_cast<std::size_t>(cols)) * kW;
    const int oy = static_cast<int>(p / static_cast<std::size_t>(cols)) * kH;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& s : panel.series)
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        x0 = std::min(x0, s.x[i]);
        x1 = std::max(x1, s.x[i]);
        y0 = std::min(y0, s.y[i]);
        y1 = std::max(y1, s.y[i]);
      }
    if (panel.unit_range) y0 = 0.0, y1 = 1.0;
    if (x0 > x1) x0 = 0.0, x1 = 1.0;
    if (y0 > y1) y0 = 0.0, y1 = 1.0;
    if (x1 - x0 < 1e-12) x1 = x0 + 1.0;
    if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
    const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
    auto to_px = [&](double x, double y) {
      return cv::Point(ox + kLeft + static_cast<int>(std::lround((x - x0) / (x1 - x0) * pw)),
                       oy + kTop + ph - static_cast<int>(std::lround((y - y0) / (y1 - y0) * ph)));
    };
    cv::rectangle(img, cv::Rect(ox + kLeft, oy + kTop, pw, ph), cv::Scalar(120, 120, 120), 1);
    for (int g = 1; g < 4; ++g) {  // light grid at quarters
      const int yy = oy + kTop + ph * g / 4;
      cv::line(img, {ox + kLeft, yy}, {ox + kLeft + pw, yy}, cv::Scalar(230, 230, 230), 1);
    }
    cv::putText(img, panel.title, {ox + kLeft, oy + 20}, font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    auto label = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g", v);
      return std::string(buf);
    };
    cv::putText(img, label(y1), {ox + 4, oy + kTop + 10}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    cv::putText(img, label(y0), {ox + 4, oy + kTop + ph}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    cv::putText(img, label(x0), {ox + kLeft, oy + kTop + ph + 16}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    cv::putText(img, label(x1), {ox + kLeft + pw - 50, oy + kTop + ph + 16}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    cv::putText(img, x_label, {ox + kLeft + pw / 2 - 40, oy + kTop + ph + 34}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    int legend_x = ox + kLeft + 8;
    for (const auto& s : panel.series) {
      const cv::Scalar colour(s.rgb[2], s.rgb[1], s.rgb[0]);
      std::vector<cv::Point> pts;
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) pts.push_back(to_px(s.x[i], std::clamp(s.y[i], y0, y1)));
      if (pts.size() == 1) cv::circle(img, pts[0], 2, colour, cv::FILLED);
      if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
      cv::line(img, {legend_x, oy + kTop + 12}, {legend_x + 16, oy + kTop + 12}, colour, 2);
      cv::putText(img, s.name, {legend_x + 20, oy + kTop + 16}, font, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      legend_x += 30 + 8 * static_cast<int>(s.name.size());
    }
  }
  save(img, file);
}

void write_histogram_png(const std::vector<std::int64_t>& counts, double bin_width, const std::string& x_label,
                         double marker, const std::string& title, const std::filesystem::path& file) {
  constexpr int kW = 640, kH = 320, kLeft = 50, kRight = 16, kTop = 34, kBottom = 46;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const int pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  const int n = std::max<int>(1, static_cast<int>(counts.size()));
  std::int64_t total = 0, top = 1;
  for (auto c : counts) total += c, top = std::max(top, c);
  cv::rectangle(img, cv::Rect(kLeft, kTop, pw, ph), cv::Scalar(120, 120, 120), 1);
  cv::putText(img, title, {kLeft, 22}, font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char buf[64];
  for (int b = 0; b < static_cast<int>(counts.size()); ++b) {
    const int x0 = kLeft + pw * b / n, x1 = kLeft + pw * (b + 1) / n;
    const int h = static_cast<int>(std::lround(static_cast<double>(counts[static_cast<std::size_t>(b)]) / static_cast<double>(top) * (ph - 14)));
    cv::rectangle(img, cv::Rect(x0 + 1, kTop + ph - h, std::max(1, x1 - x0 - 2), h), cv::Scalar(180, 119, 31), cv::FILLED);
    if (total > 0 && counts[static_cast<std::size_t>(b)] > 0) {
      std::snprintf(buf, sizeof buf, "%.0f%%", 100.0 * static_cast<double>(counts[static_cast<std::size_t>(b)]) / static_cast<double>(total));
      cv::putText(img, buf, {x0 + 2, kTop + ph - h - 3}, font, 0.3, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    if (b % 3 == 0) {
      std::snprintf(buf, sizeof buf, "%g", b * bin_width);
      cv::putText(img, buf, {x0, kTop + ph + 14}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    }
  }
  if (std::isfinite(marker)) {
    const int x = kLeft + static_cast<int>(std::lround(marker / (bin_width * n) * pw));
    cv::line(img, {x, kTop}, {x, kTop + ph}, cv::Scalar(40, 40, 214), 1);
  }
  std::snprintf(buf, sizeof buf, "%lld steps", static_cast<long long>(total));
  cv::putText(img, buf, {kLeft + pw - 110, kTop + 14}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  cv::putText(img, x_label, {kLeft + pw / 2 - 120, kTop + ph + 34}, font, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  save(img, file);
}

}  // namespace apnav
