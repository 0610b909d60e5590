/// @file
/// @brief The run's pictures (the plan's are in plan_pictures.cpp).
#include "nav4d/viz/pictures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>

#include "nav4d/core/error.hpp"
#include "picture_format.hpp"

namespace nav4d::viz {
using detail::fmt;
using detail::picture;

namespace {

double seconds(const imu::Pose4D& p, const imu::Pose4D& p0) { return static_cast<double>(p.t_ns - p0.t_ns) * 1e-9; }

bool at_rest(const imu::Pose4D& p, double rest_speed) {
  return (p.flags & imu::kFlagAtRest) != 0 || p.speed < rest_speed;
}

/// Fits projected 2-D points into a pixel box keeping the aspect ratio (y up).
struct Fit {
  Eigen::Vector2d lo, hi;
  double s = 1;
  Eigen::Vector2d off;
  Fit(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector4d& box) {
    lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Eigen::Vector2d span = (hi - lo).cwiseMax(Eigen::Vector2d::Constant(1e-9));
    s = std::min((box(2) - box(0)) / span.x(), (box(3) - box(1)) / span.y());
    const Eigen::Vector2d used = span * s;
    off = Eigen::Vector2d(box(0) + 0.5 * ((box(2) - box(0)) - used.x()), box(3) - 0.5 * ((box(3) - box(1)) - used.y()));
  }
  [[nodiscard]] Eigen::Vector2d px(const Eigen::Vector2d& p) const {
    return {off.x() + (p.x() - lo.x()) * s, off.y() - (p.y() - lo.y()) * s};
  }
};

std::vector<std::size_t> arrow_samples(std::size_t n_poses, int arrows) {
  std::vector<std::size_t> out;
  if (n_poses == 0) return out;
  const int k = std::max(2, arrows);
  for (int i = 0; i < k; ++i)
    out.push_back(
        static_cast<std::size_t>(std::llround(static_cast<double>(i) * static_cast<double>(n_poses - 1) / (k - 1))));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

/// At most `n` points of a polyline, evenly spread, ends kept (long runs stay small pictures).
std::vector<Eigen::Vector2d> decimate(const std::vector<Eigen::Vector2d>& line, std::size_t n = 4000) {
  if (line.size() <= n) return line;
  std::vector<Eigen::Vector2d> out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(line[k * (line.size() - 1) / (n - 1)]);
  return out;
}

/// Indices of a sampled series reduced to about 2 * buckets, by time order: the first and last
/// sample, and in each bucket of consecutive samples its lowest and highest finite value, so that
/// a spike (the top speed, a clamp) survives decimation.
std::vector<std::size_t> decimate_keep_extremes(std::size_t n, const std::function<double(std::size_t)>& value,
                                                std::size_t buckets = 1000) {
  std::vector<std::size_t> out;
  if (n == 0) return out;
  const std::size_t per = std::max<std::size_t>(1, (n + buckets - 1) / buckets);
  out.push_back(0);
  for (std::size_t b = 0; b < n; b += per) {
    const std::size_t e = std::min(n, b + per);
    std::size_t lo = b, hi = b;
    for (std::size_t i = b; i < e; ++i) {
      const double v = value(i);
      if (!std::isfinite(v)) continue;
      if (!std::isfinite(value(lo)) || v < value(lo)) lo = i;
      if (!std::isfinite(value(hi)) || v > value(hi)) hi = i;
    }
    out.push_back(std::min(lo, hi));
    out.push_back(std::max(lo, hi));
  }
  out.push_back(n - 1);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

std::vector<std::size_t> report_samples(const std::vector<imu::Pose4D>& poses, std::size_t n) {
  std::vector<std::size_t> out;
  if (poses.empty()) return out;
  const double t0 = 0.0, t1 = seconds(poses.back(), poses.front());
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = n > 1 ? t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(n - 1) : t0;
    while (j + 1 < poses.size() && seconds(poses[j + 1], poses.front()) <= t) ++j;
    if (out.empty() || out.back() != j) out.push_back(j);
  }
  if (out.back() != poses.size() - 1) out.push_back(poses.size() - 1);
  return out;
}

Picture draw_schlingel(const std::vector<imu::Pose4D>& poses, const std::vector<std::size_t>& samples,
                       const std::filesystem::path& file, const SchlingelOptions& o) {
  if (poses.size() < 2) throw InvalidArgument("the Schlingel diagram needs at least 2 poses");
  // Directions of the four axes in the picture plane (y up), as in the paper's tensor-basis figure.
  const Eigen::Vector2d e_zeta = Eigen::Vector2d(-56, -60).normalized();
  const Eigen::Vector2d e_x = Eigen::Vector2d(111, -13).normalized();
  const Eigen::Vector2d e_y = Eigen::Vector2d(35, 101).normalized();
  const Eigen::Vector2d e_z = Eigen::Vector2d(-95, 84).normalized();
  const imu::Pose4D& p0 = poses.front();
  double zmax = 1e-9, smax = 1e-9;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : poses) {
    zmax = std::max(zmax, std::abs(p.zeta - p0.zeta));
    lo = lo.cwiseMin(p.p - p0.p);
    hi = hi.cwiseMax(p.p - p0.p);
  }
  smax = std::max(1e-3, (hi - lo).maxCoeff());
  // Spatial axes share one scale (metres); zeta gets its own so it spans a similar length.
  const double k_zeta = smax / zmax;
  auto proj = [&](double zeta, const Eigen::Vector3d& p) {
    return Eigen::Vector2d(k_zeta * zeta * e_zeta + p.x() * e_x + p.y() * e_y + p.z() * e_z);
  };
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : poses) pts.push_back(proj(p.zeta - p0.zeta, p.p - p0.p));
  // Axis end points belong to the picture too.
  std::vector<Eigen::Vector2d> all = pts;
  const double axis_len = 1.1 * smax;
  for (const auto& e : {e_zeta, e_x, e_y, e_z}) {
    all.push_back(e * axis_len);
    all.push_back(-0.15 * e * axis_len);
  }
  const int W = 900, H = 700;
  Canvas cv(W, H);
  const Fit fit(all, Eigen::Vector4d(60, 70, W - 60, H - 60));
  Picture pic = picture(file, "Schlingel diagram", W, H);
  cv.text({W / 2.0, 30}, "Schlingel diagram: 4D trajectory in (ζ, x, y, z)", 15, 0.5, colors::kBlack, true);
  // Axes from the origin (the first pose), with labels and units.
  const Eigen::Vector2d origin = fit.px(Eigen::Vector2d::Zero());
  const double zeta_len = zmax * 1.1;
  const std::vector<std::pair<Eigen::Vector2d, std::string>> labels = {
      {e_zeta, "ζ = c·t [m] (to " + fmt(zeta_len) + " m; c = " + fmt(o.c) + " m/s)"},
      {e_x, "x [m] (to " + fmt(axis_len) + ")"},
      {e_y, "y [m] (to " + fmt(axis_len) + ")"},
      {e_z, "z [m] (to " + fmt(axis_len) + ")"}};
  for (const auto& [e, label] : labels) {
    const Eigen::Vector2d end = fit.px(e * axis_len);
    cv.arrow(origin, end, colors::kSchlingel, 1.4, 9);
    cv.segment(origin, fit.px(-0.15 * e * axis_len), colors::kSchlingel, 0.8, true);
    cv.text(end + (end - origin).normalized() * 14 + Eigen::Vector2d(0, 4), label, 11.5,
            end.x() < origin.x() ? 1.0 : 0.0, colors::kSchlingel);
    ++pic.stats.axes;
  }
  // The world line.
  std::vector<Eigen::Vector2d> line;
  for (const auto& p : pts) line.push_back(fit.px(p));
  cv.line(decimate(line), colors::kRed, 1.6);
  pic.stats.line_points += std::min<std::size_t>(line.size(), 4000);
  // Arrows.
  double vmax = 0;
  for (const auto& p : poses) vmax = std::max(vmax, p.speed);
  const double arrow_px = 38.0;
  std::vector<std::size_t> at = arrow_samples(poses.size(), o.arrows);
  // The moment of top speed always gets its (highlighted) arrow.
  std::size_t i_top = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (poses[i].speed > poses[i_top].speed) i_top = i;
  }
  at.push_back(i_top);
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  for (std::size_t i : at) {
    const auto& p = poses[i];
    const Eigen::Vector2d base = fit.px(pts[i]);
    // Orientation: the body's forward axis (x_b) in the world, projected.
    const Eigen::Vector3d fwd = p.q_world_body * Eigen::Vector3d::UnitX();
    Eigen::Vector2d d = proj(0.0, fwd);
    if (d.norm() > 1e-9) {
      d = Eigen::Vector2d(d.x(), -d.y()).normalized() * 0.6 * arrow_px;
      cv.arrow(base, base + d, colors::kBlack, 1.2, 7);
      ++pic.stats.orientation_arrows;
    }
    // Velocity: the spatial velocity projected, length growing with speed; none at rest.
    if (at_rest(p, o.rest_speed)) {
      ++pic.stats.rest_samples_without_arrow;
      continue;
    }
    Eigen::Vector2d v = proj(0.0, p.v);
    if (v.norm() < 1e-12 || vmax <= 0) continue;
    v = Eigen::Vector2d(v.x(), -v.y()).normalized() * (0.25 + 0.75 * p.speed / vmax) * arrow_px;
    const bool top = p.speed >= o.top_share * vmax;
    cv.arrow(base, base + v, top ? colors::kYellow : colors::kBlue, top ? 2.4 : 1.6, 8);
    ++pic.stats.velocity_arrows;
    if (top) ++pic.stats.highlighted_arrows;
  }
  cv.dot(line.front(), 4, colors::kGreen);
  cv.dot(line.back(), 4, colors::kBlack);
  const std::vector<Canvas::LegendEntry> legend = {
      {colors::kRed, "4D trajectory (world line)", 'l'},
      {colors::kBlack, "sensor orientation (x_b)", 'a'},
      {colors::kBlue, "velocity (length ~ speed)", 'a'},
      {colors::kYellow, "velocity at top speed " + fmt(vmax) + " m/s", 'a'},
      {colors::kGreen, "start", 'd'}};
  cv.legend({W - 215.0, 50}, legend);
  pic.stats.legend_entries = static_cast<int>(legend.size());
  cv.text({20, H - 14.0},
          "spatial axes share one scale; ζ is scaled by " + fmt(k_zeta) + " to fit; no velocity arrow at rest (v = 0)",
          10, 0.0, colors::kGrey);
  for (std::size_t i : samples) pic.marker_px.push_back(fit.px(pts[i]));
  cv.save(file);
  return pic;
}

Picture draw_euclidean(const std::vector<imu::Pose4D>& poses, const std::vector<std::size_t>& samples,
                       const std::filesystem::path& file, EuclideanView view, double az_deg, double el_deg) {
  if (poses.size() < 2) throw InvalidArgument("a trajectory picture needs at least 2 poses");
  const int W = 900, H = 640;
  Canvas cv(W, H);
  Picture pic = picture(file, "", W, H);
  const double az = az_deg * M_PI / 180.0, el = el_deg * M_PI / 180.0;
  // Oblique: a camera at azimuth az, elevation el looking at the trajectory.
  auto oblique = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(
        -std::sin(az) * p.x() + std::cos(az) * p.y(),
        -std::sin(el) * std::cos(az) * p.x() - std::sin(el) * std::sin(az) * p.y() + std::cos(el) * p.z());
  };
  auto plane = [&](const Eigen::Vector3d& p) {
    if (view == EuclideanView::kTop) return Eigen::Vector2d(p.x(), p.y());
    if (view == EuclideanView::kSide) return Eigen::Vector2d(p.x(), p.z());
    return oblique(p);
  };
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& p : poses) {
    lo = lo.cwiseMin(plane(p.p));
    hi = hi.cwiseMax(plane(p.p));
  }
  const Eigen::Vector2d pad = ((hi - lo) * 0.08).cwiseMax(Eigen::Vector2d::Constant(0.5));
  lo -= pad;
  hi += pad;
  const Eigen::Vector4d box(80, 60, W - 40, H - 70);
  std::function<Eigen::Vector2d(const Eigen::Vector3d&)> px;
  std::optional<Axes> axes;
  std::optional<Fit> fit;
  if (view == EuclideanView::kOblique) {
    pic.title = "Euclidean view (Figure 1)";
    cv.text({W / 2.0, 30}, "Euclidean trajectory: positions (red) and sensor orientation (black)", 14, 0.5,
            colors::kBlack, true);
    std::vector<Eigen::Vector2d> corners = {lo, hi};
    fit.emplace(corners, box);
    px = [&](const Eigen::Vector3d& p) { return fit->px(oblique(p)); };
    // x, y, z axes in metres at the low corner, with a nice length.
    const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
    const auto ticks = nice_ticks(0, span / 3.0, 1);
    const double L = ticks.size() > 1 ? ticks[1] : span / 4.0;
    Eigen::Vector3d base = Eigen::Vector3d::Constant(1e300);
    for (const auto& p : poses) base = base.cwiseMin(p.p);
    const std::array<std::pair<Eigen::Vector3d, const char*>, 3> ax = {
        {{Eigen::Vector3d::UnitX(), "x"}, {Eigen::Vector3d::UnitY(), "y"}, {Eigen::Vector3d::UnitZ(), "z"}}};
    for (const auto& [e, name] : ax) {
      const Eigen::Vector2d a = px(base), b = px(base + e * L);
      cv.arrow(a, b, colors::kSchlingel, 1.4, 8);
      cv.text(b + (b - a).normalized() * 12 + Eigen::Vector2d(0, 4), std::string(name) + " [m] (" + fmt(L) + " m)", 11,
              0.5, colors::kSchlingel);
      ++pic.stats.axes;
    }
    cv.text({20, H - 14.0}, "view azimuth " + fmt(az_deg) + "°, elevation " + fmt(el_deg) + "°", 10, 0.0,
            colors::kGrey);
  } else {
    const bool top = view == EuclideanView::kTop;
    pic.title = top ? "Top view (x-y)" : "Side view (x-z)";
    axes.emplace(Axes::equal(box, {lo.x(), hi.x()}, {lo.y(), hi.y()}));
    axes->draw(cv, "x [m]", top ? "y [m]" : "z [m]", top ? "Top view: x-y [m]" : "Side view: x-z [m]");
    pic.stats.axes = 2;
    px = [&](const Eigen::Vector3d& p) { return axes->px(plane(p)); };
  }
  std::vector<Eigen::Vector2d> line;
  for (const auto& p : poses) line.push_back(px(p.p));
  cv.line(decimate(line), Rgb{0.95, 0.6, 0.6}, 1.0);
  pic.stats.line_points += std::min<std::size_t>(line.size(), 4000);
  for (std::size_t i : arrow_samples(poses.size(), 150)) {
    cv.dot(line[i], 2.6, colors::kRed);
    ++pic.stats.dots;
  }
  const double arrow_len = 28;
  for (std::size_t i : arrow_samples(poses.size(), 40)) {
    const Eigen::Vector3d fwd = poses[i].q_world_body * Eigen::Vector3d::UnitX();
    Eigen::Vector2d d = px(poses[i].p + fwd * 1e-3) - line[i];
    if (d.norm() < 1e-9) continue;
    cv.arrow(line[i], line[i] + d.normalized() * arrow_len, colors::kBlack, 1.1, 6);
    ++pic.stats.orientation_arrows;
  }
  const std::vector<Canvas::LegendEntry> legend = {{colors::kRed, "position", 'd'},
                                                   {colors::kBlack, "sensor orientation (x_b)", 'a'}};
  cv.legend({W - 215.0, 50}, legend);
  pic.stats.legend_entries = 2;
  for (std::size_t i : samples) pic.marker_px.push_back(px(poses[i].p));
  cv.save(file);
  return pic;
}

Picture draw_gnss(const std::vector<imu::Pose4D>& poses, const std::vector<FixMark>& fixes,
                  const std::vector<Eigen::Vector3d>& reference, const std::vector<double>& reference_t_s,
                  const std::filesystem::path& file) {
  if (poses.size() < 2) throw InvalidArgument("the GNSS picture needs at least 2 poses");
  const int W = 900, H = 1000;
  Canvas cv(W, H);
  Picture pic = picture(file, "GPS: the fused track over the fixes", W, H);
  Eigen::Vector2d lo(poses[0].p.x(), poses[0].p.y()), hi = lo;
  for (const auto& p : poses) lo = lo.cwiseMin(p.p.head<2>()), hi = hi.cwiseMax(p.p.head<2>());
  for (const auto& f : fixes) lo = lo.cwiseMin(f.p.head<2>()), hi = hi.cwiseMax(f.p.head<2>());
  const Axes top = Axes::equal({70, 50, W - 30.0, 640}, {lo.x(), hi.x()}, {lo.y(), hi.y()});
  top.draw(cv, "east [m]", "north [m]", pic.title);
  pic.stats.axes = 2;
  std::vector<Eigen::Vector2d> ref_line;
  for (const auto& r : reference) ref_line.push_back(top.px(r.x(), r.y()));
  if (!ref_line.empty()) cv.line(decimate(ref_line), colors::kGreen, 1.4);
  for (const auto& f : fixes) {
    cv.dot(top.px(f.p.x(), f.p.y()), 1.8, f.used ? colors::kGrey : colors::kYellow);
    ++pic.stats.dots;
  }
  std::vector<Eigen::Vector2d> line;
  for (const auto& p : poses) line.push_back(top.px(p.p.x(), p.p.y()));
  cv.line(decimate(line), colors::kRed, 1.2);
  pic.stats.line_points += std::min<std::size_t>(line.size(), 4000);
  // A scale bar of a round length near a fifth of the plot's width.
  const double span_m = (W - 100.0) / top.sx();
  const double raw = span_m / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(std::max(raw, 1e-9))));
  const double bar_m = raw >= 5 * mag ? 5 * mag : raw >= 2 * mag ? 2 * mag : mag;
  const Eigen::Vector2d b0(90.0, 620.0), b1(90.0 + bar_m * top.sx(), 620.0);
  cv.segment(b0, b1, colors::kBlack, 3.0);
  cv.text({(b0.x() + b1.x()) / 2, 612.0}, tick_label(bar_m) + " m", 11.0, 0.5);
  std::vector<Canvas::LegendEntry> legend = {{colors::kRed, "fused track", 'l'},
                                             {colors::kGrey, "fixes used", 'd'},
                                             {colors::kYellow, "fixes not used (gated, outage)", 'd'}};
  if (!ref_line.empty()) legend.push_back({colors::kGreen, "reference", 'l'});
  cv.legend({W - 260.0, 60}, legend);
  pic.stats.legend_entries = static_cast<int>(legend.size());
  // Below: distances over time.
  const double t0 = static_cast<double>(poses[0].t_ns) * 1e-9;
  const auto at = [&](double t_s) {
    const auto t_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
    const auto it = std::lower_bound(poses.begin(), poses.end(), t_ns,
                                     [](const imu::Pose4D& p, std::int64_t t) { return p.t_ns < t; });
    return it == poses.end() ? poses.back().p : it->p;
  };
  std::vector<Eigen::Vector2d> fix_d, ref_d;
  double ymax = 0.5;
  for (const auto& f : fixes) {
    const double d = (f.p - at(f.t_s)).head<2>().norm();
    fix_d.emplace_back(f.t_s - t0, d);
    ymax = std::max(ymax, std::min(d, 20.0));
  }
  for (std::size_t i = 0; i < reference.size() && i < reference_t_s.size(); ++i) {
    const double d = (reference[i] - at(reference_t_s[i])).head<2>().norm();
    ref_d.emplace_back(reference_t_s[i] - t0, d);
    ymax = std::max(ymax, std::min(d, 20.0));
  }
  const double t_end = static_cast<double>(poses.back().t_ns) * 1e-9 - t0;
  const Axes low({70, 700, W - 30.0, H - 50.0}, {0.0, t_end}, {0.0, ymax * 1.05});
  low.draw(cv, "t [s]", "horizontal distance [m]", "fixes from the track; the track from the reference");
  pic.stats.axes += 2;
  for (const auto& d : fix_d) cv.dot(low.px(d.x(), std::min(d.y(), ymax)), 1.5, colors::kGrey);
  std::vector<Eigen::Vector2d> rl;
  for (const auto& d : ref_d) rl.push_back(low.px(d.x(), std::min(d.y(), ymax)));
  if (!rl.empty()) cv.line(decimate(rl), colors::kGreen, 1.2);
  cv.save(file);
  return pic;
}

Picture draw_time_series(const std::vector<imu::Pose4D>& poses, const std::vector<std::size_t>& samples,
                         const std::filesystem::path& file) {
  if (poses.size() < 2) throw InvalidArgument("time series need at least 2 poses");
  const int W = 900, H = 980;
  Canvas cv(W, H);
  Picture pic = picture(file, "Time series", W, H);
  const imu::Pose4D& p0 = poses.front();
  const double t1 = std::max(1e-9, seconds(poses.back(), p0));
  // Each line decimated to about 2000 points by time, each bucket's extremes kept.
  struct Panel {
    std::string title, unit;
    std::vector<std::pair<std::string, std::function<double(const imu::Pose4D&)>>> series;
  };
  const std::vector<Rgb> palette = {colors::kBlue,      colors::kRed,       colors::kGreen,
                                    Rgb{0.6, 0.2, 0.7}, Rgb{0.9, 0.5, 0.0}, Rgb{0.3, 0.3, 0.3}};
  const std::vector<Panel> panels = {
      {"speed", "m/s", {{"|v|", [](const imu::Pose4D& p) { return p.speed; }}}},
      {"Lorentz factor Γ", "", {{"Γ", [](const imu::Pose4D& p) { return p.gamma; }}}},
      {"temporal translation T_ζ (Eq. 8)", "m", {{"T_ζ", [](const imu::Pose4D& p) { return p.t_zeta; }}}},
      {"rotation angles",
       "rad",
       {{"ψ", [](const imu::Pose4D& p) { return p.angles.psi; }},
        {"θ", [](const imu::Pose4D& p) { return p.angles.theta; }},
        {"φ", [](const imu::Pose4D& p) { return p.angles.phi; }},
        {"ψ'", [](const imu::Pose4D& p) { return p.angles.psi_p; }},
        {"θ'", [](const imu::Pose4D& p) { return p.angles.theta_p; }},
        {"φ'", [](const imu::Pose4D& p) { return p.angles.phi_p; }}}},
  };
  const double top0 = 50, ph = 150, gap = 50;
  std::vector<Axes> axes_list;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const auto& pn = panels[k];
    double lo = 1e300, hi = -1e300;
    std::vector<std::vector<std::size_t>> kept;
    for (const auto& [name, f] : pn.series) {
      const auto& fn = f;
      kept.push_back(decimate_keep_extremes(poses.size(), [&](std::size_t i) { return fn(poses[i]); }));
      for (std::size_t i : kept.back()) {
        const double v = f(poses[i]);
        if (std::isfinite(v)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
    }
    if (lo > hi) lo = 0.0, hi = 1.0;  // no finite value in the panel
    pic.stats.value_ranges.emplace_back(lo, hi);
    const Eigen::Vector2d range = drawable_range(lo, hi);
    lo = range.x(), hi = range.y();
    const double pad = 0.05 * (hi - lo);
    const double top = top0 + static_cast<double>(k) * (ph + gap);
    Axes ax(Eigen::Vector4d(80, top, W - 150, top + ph), {0.0, t1}, {lo - pad, hi + pad});
    ax.draw(cv, "", pn.unit.empty() ? pn.title : pn.title + " [" + pn.unit + "]");
    ++pic.stats.axes;
    for (std::size_t s = 0; s < pn.series.size(); ++s) {
      std::vector<Eigen::Vector2d> line;
      for (std::size_t i : kept[s]) line.push_back(ax.px(seconds(poses[i], p0), pn.series[s].second(poses[i])));
      cv.line(line, palette[s % palette.size()], 1.2);
      pic.stats.line_points += line.size();
      if (pn.series.size() > 1) {
        cv.segment({W - 140.0, top + 12 + 16.0 * static_cast<double>(s)},
                   {W - 118.0, top + 12 + 16.0 * static_cast<double>(s)}, palette[s % palette.size()], 2);
        cv.text({W - 112.0, top + 16 + 16.0 * static_cast<double>(s)}, pn.series[s].first, 10.5);
        ++pic.stats.legend_entries;
      }
    }
    axes_list.push_back(ax);
  }
  // Flags as rows of ticks.
  const double ftop = top0 + static_cast<double>(panels.size()) * (ph + gap);
  Axes fax(Eigen::Vector4d(80, ftop, W - 150, ftop + 110), {0.0, t1}, {0.0, 5.0});
  fax.draw(cv, "t [s]", "flags");
  ++pic.stats.axes;
  const std::vector<std::pair<std::uint32_t, std::string>> flags = {{imu::kFlagAtRest, "at rest"},
                                                                    {imu::kFlagZupt, "zero-velocity update"},
                                                                    {imu::kFlagAccelRejected, "accel rejected"},
                                                                    {imu::kFlagMagRejected, "mag rejected"},
                                                                    {imu::kFlagSuperluminal, "v >= c clamped"}};
  for (std::size_t f = 0; f < flags.size(); ++f) {
    const double y = 4.5 - static_cast<double>(f);
    // Runs of set flags as bars.
    std::size_t i = 0;
    while (i < poses.size()) {
      if (!(poses[i].flags & flags[f].first)) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < poses.size() && (poses[j + 1].flags & flags[f].first)) ++j;
      Eigen::Vector2d a = fax.px(seconds(poses[i], p0), y + 0.3), b = fax.px(seconds(poses[j], p0), y - 0.3);
      if (b.x() - a.x() < 1) b.x() = a.x() + 1;
      cv.rect(a, b, palette[f % palette.size()], 0.8);
      i = j + 1;
    }
    cv.text({W - 140.0, fax.px(0, y).y() + 4}, flags[f].second, 10);
    ++pic.stats.legend_entries;
  }
  // The marker of the report moves along the speed panel.
  for (std::size_t i : samples) pic.marker_px.push_back(axes_list[0].px(seconds(poses[i], p0), poses[i].speed));
  cv.save(file);
  return pic;
}

}  // namespace nav4d::viz
