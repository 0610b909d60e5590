/// @file
/// @brief The plan's pictures: x-y with time as colour, and the x-t / y-t world lines.
#include <algorithm>
#include <limits>
#include <string>

#include "nav4d/viz/pictures.hpp"
#include "picture_format.hpp"

namespace nav4d::viz {
using detail::fmt;
using detail::picture;

namespace {

/// The obstacles a plan's pictures draw: the kPlanObstaclesDrawn nearest the robot, in scenario order.
std::vector<const planning::MovingObstacle*> drawn_obstacles(const planning::Scenario& sc, const planning::Plan& plan) {
  std::vector<std::size_t> idx(sc.obstacles.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  if (idx.size() > kPlanObstaclesDrawn) {
    const auto clearance = [&](std::size_t i) {
      return i < plan.min_clearance_m.size() ? plan.min_clearance_m[i] : std::numeric_limits<double>::infinity();
    };
    std::nth_element(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(kPlanObstaclesDrawn), idx.end(),
                     [&](std::size_t a, std::size_t b) { return clearance(a) < clearance(b); });
    idx.resize(kPlanObstaclesDrawn);
    std::sort(idx.begin(), idx.end());
  }
  std::vector<const planning::MovingObstacle*> out;
  for (const std::size_t i : idx) out.push_back(&sc.obstacles[i]);
  return out;
}

}  // namespace

std::vector<Picture> draw_plan(const planning::Scenario& sc, const planning::Plan& plan,
                               const std::vector<std::size_t>& samples, const std::filesystem::path& file_xy,
                               const std::filesystem::path& file_xt) {
  std::vector<Picture> out;
  const std::vector<const planning::MovingObstacle*> drawn = drawn_obstacles(sc, plan);
  const std::string left_out = drawn.size() < sc.obstacles.size()
                                   ? " (the " + std::to_string(drawn.size()) + " nearest of " +
                                         std::to_string(sc.obstacles.size()) + " obstacles)"
                                   : "";
  const auto& m = sc.map;
  const double t0 = sc.start_time, t1 = std::max(t0 + 1e-6, plan.arrival_time);
  const Eigen::Vector2d lo = m.origin, hi = m.origin + m.resolution * Eigen::Vector2d(m.width, m.height);
  {
    const int W = 820, H = 780;
    Canvas cv(W, H);
    Picture pic = picture(file_xy, "Plan (x-y, time as colour)", W, H);
    const Axes ax = Axes::equal(Eigen::Vector4d(70, 60, W - 120, H - 60), {lo.x(), hi.x()}, {lo.y(), hi.y()});
    // Occupied cells as one rectangle per run of a row (a 256 x 256 map holds thousands of cells:
    // one element each made the SVG megabytes).
    for (int iy = 0; iy < m.height; ++iy) {
      for (int ix = 0; ix < m.width;) {
        if (!m.occ(ix, iy)) {
          ++ix;
          continue;
        }
        int end = ix + 1;
        while (end < m.width && m.occ(end, iy)) ++end;
        // Overlapping the next row by a fraction of a pixel: no antialiased seam between rows.
        const Eigen::Vector2d pad(0.0, 0.35);
        cv.rect(ax.px(m.origin + m.resolution * Eigen::Vector2d(ix, iy)) + pad,
                ax.px(m.origin + m.resolution * Eigen::Vector2d(end, iy + 1)) - pad, colors::kGrey, 1.0);
        ix = end;
      }
    }
    ax.draw(cv, "x [m]", "y [m]", "Plan among moving obstacles (colour = time)" + left_out);
    // Obstacles: their paths over the plan's time, coloured by time, with tubes (circles) at a few times.
    for (const planning::MovingObstacle* op : drawn) {
      const planning::MovingObstacle& o = *op;
      // 40 steps of the path in 10 pieces of one colour each.
      const int n = 40, per_piece = 4;
      for (int k = 0; k < n; k += per_piece) {
        std::vector<Eigen::Vector2d> line;
        for (int j = k; j <= k + per_piece; ++j) line.push_back(ax.px(o.position(t0 + (t1 - t0) * j / n)));
        cv.line(line, colormap((k + 0.5 * per_piece) / n), 1.0);
      }
      for (int k = 0; k <= 4; ++k) {
        const double t = t0 + (t1 - t0) * k / 4.0;
        cv.circle(ax.px(o.position(t)), o.radius * ax.sx(), colormap((t - t0) / (t1 - t0)), 0.6, 0.15);
      }
    }
    // The robot's path in at most 200 pieces, each in the colour of its middle time (a sample
    // every few milliseconds made tens of thousands of segments).
    const auto& tr = plan.trajectory;
    const std::size_t piece = std::max<std::size_t>(1, (tr.size() + 199) / 200);
    for (std::size_t a = 0; a + 1 < tr.size(); a += piece) {
      const std::size_t b = std::min(tr.size() - 1, a + piece);
      std::vector<Eigen::Vector2d> line;
      for (std::size_t i = a; i <= b; ++i) line.push_back(ax.px(tr[i].p));
      cv.line(line, colormap((0.5 * (tr[a].t + tr[b].t) - t0) / (t1 - t0)), 3.0);
    }
    cv.dot(ax.px(sc.start), 5, colors::kGreen);
    cv.dot(ax.px(sc.goal), 5, colors::kBlack);
    // Colour bar for time.
    for (int k = 0; k < 100; ++k) {
      cv.rect({W - 90.0, 80 + 5.0 * (99 - k)}, {W - 70.0, 85 + 5.0 * (99 - k)}, colormap(k / 99.0), 1.0);
    }
    cv.text({W - 65.0, 88}, fmt(t1, 4) + " s", 10);
    cv.text({W - 65.0, 580}, fmt(t0, 4) + " s", 10);
    cv.text({W - 95.0, 70}, "time", 10.5);
    cv.legend({80, 70}, {{colors::kGreen, "start", 'd'},
                         {colors::kBlack, "goal", 'd'},
                         {colormap(0.5), "robot (thick), obstacles (thin)", 'l'}});
    pic.stats.legend_entries = 3;
    pic.stats.axes = 2;
    for (std::size_t i : samples) pic.marker_px.push_back(ax.px(tr[i].p));
    out.push_back(pic);
    cv.save(file_xy);
  }
  {
    const int W = 900, H = 620;
    Canvas cv(W, H);
    Picture pic = picture(file_xt, "Plan in space-time (x-t, y-t)", W, H);
    for (int k = 0; k < 2; ++k) {
      const double top = 60 + k * 280.0;
      const Axes ax(Eigen::Vector4d(80, top, W - 40, top + 210), {t0, t1},
                    {k == 0 ? lo.x() : lo.y(), k == 0 ? hi.x() : hi.y()});
      ax.draw(cv, k == 1 ? "t [s]" : "", k == 0 ? "x [m]" : "y [m]",
              k == 0 ? "World lines: x over t (obstacle tubes shaded)" + left_out : std::string("y over t"));
      for (const planning::MovingObstacle* op : drawn) {
        const planning::MovingObstacle& o = *op;
        std::vector<Eigen::Vector2d> up, dn;
        for (int j = 0; j <= 60; ++j) {
          const double t = t0 + (t1 - t0) * j / 60.0;
          const double c = o.position(t)[k];
          up.push_back(ax.px(t, c + o.radius));
          dn.push_back(ax.px(t, c - o.radius));
        }
        cv.line(up, Rgb{0.75, 0.75, 0.85}, 0.7);
        cv.line(dn, Rgb{0.75, 0.75, 0.85}, 0.7);
      }
      std::vector<Eigen::Vector2d> rob;
      for (const auto& s : plan.trajectory) rob.push_back(ax.px(s.t, s.p[k]));
      cv.line(rob, colors::kRed, 2.2);
      pic.stats.axes += 1;
      if (k == 0) {
        for (std::size_t i : samples) pic.marker_px.push_back(ax.px(plan.trajectory[i].t, plan.trajectory[i].p.x()));
      }
    }
    cv.legend({W - 250.0, 70},
              {{colors::kRed, "robot", 'l'}, {Rgb{0.75, 0.75, 0.85}, "obstacle tubes (±radius)", 'l'}});
    pic.stats.legend_entries = 2;
    out.push_back(pic);
    cv.save(file_xt);
  }
  return out;
}

}  // namespace nav4d::viz
