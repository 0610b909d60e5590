/// @file
/// @brief Planning a scenario: the lattice of an attempt, the search, the tracker, the check and
/// the repairs (larger margins); the replanner.
#include "nav4d/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "nav4d/core/error.hpp"
#include "nav4d/core/format.hpp"
#include "search.hpp"
#include "tracker.hpp"

namespace nav4d::planning {

using detail::astar_search;
using detail::Lattice;
using detail::SearchResult;
using detail::sipp_search;
using detail::statically_reachable;
using detail::track;
using detail::World;

double Plan::min_clearance_dynamic() const {
  double m = std::numeric_limits<double>::infinity();
  for (double c : min_clearance_m) m = std::min(m, c);
  return m;
}

std::string to_string(NoPathReason r) {
  switch (r) {
    case NoPathReason::kBlocked: return "blocked";
    case NoPathReason::kHorizon: return "horizon too short";
    case NoPathReason::kExpansionLimit: return "expansion limit";
    case NoPathReason::kSafetyCheck: return "safety check";
  }
  return "unknown";
}

void PlannerSettings::validate() const {
  if (!(lattice_speed_fraction > 0 && lattice_speed_fraction <= 1)) {
    throw InvalidArgument("lattice_speed_fraction = " + fmt_num(lattice_speed_fraction) + " must be in (0, 1]");
  }
  if (steps_per_cell < 1 || steps_per_cell > 256) {
    throw InvalidArgument("steps_per_cell = " + std::to_string(steps_per_cell) + " must be in [1, 256]");
  }
  if (margin_m && !(*margin_m >= 0 && std::isfinite(*margin_m))) {
    throw InvalidArgument("margin_m = " + fmt_num(*margin_m) + " must be finite and >= 0 (unset: the default)");
  }
  if (repairs < 0 || repairs > 16) {
    throw InvalidArgument("repairs = " + std::to_string(repairs) + " must be in [0, 16]");
  }
  if (max_expansions == 0) throw InvalidArgument("max_expansions = 0 must be > 0");
  if (!(sample_dt >= 0.001 && sample_dt <= 1.0)) {
    throw InvalidArgument("sample_dt = " + fmt_num(sample_dt) + " s must be in [0.001, 1]");
  }
}

PlanOutcome plan(const Scenario& sc, const PlannerSettings& st) {
  const auto t_begin = std::chrono::steady_clock::now();
  sc.validate();
  st.validate();
  const auto& m = sc.map;
  const double v_lat = sc.robot.max_speed * st.lattice_speed_fraction;
  Lattice L;
  const double dt = m.resolution / v_lat / st.steps_per_cell;  // a straight move takes n steps
  if (sc.horizon_s / dt > 1e8) {
    // The scenario's value, so a data error (exit 1) naming its file and field.
    throw ParseError(sc.source, 0, "horizon_s",
                     "= " + fmt_num(sc.horizon_s) + " s holds more than 1e8 lattice steps of " + fmt_num(dt * 1e3, 3) +
                         " ms: shorten horizon_s or use fewer --steps-per-cell (now " +
                         std::to_string(st.steps_per_cell) + ")");
  }
  L.m_straight = st.steps_per_cell;
  L.m_diag = static_cast<int>(std::ceil(std::sqrt(2.0) * st.steps_per_cell - 1e-9));
  L.len_straight = m.resolution;
  L.len_diag = m.resolution * std::sqrt(2.0);
  if (sc.objective == Objective::kTime) {
    L.w_time = 1.0;
    L.w_len = 0.0;
  } else {
    L.w_time = sc.idle_weight;
    L.w_len = 1.0;
  }
  const auto s_cell = *m.cell_of(sc.start);
  const auto g_cell = *m.cell_of(sc.goal);
  // Default margin: the tracker's stopping distance at lattice speed, at least 3/4 of a cell
  // (a straight segment between free cell centres stays that close to them).
  double margin = st.margin_m.value_or(std::max(0.75 * m.resolution, v_lat * v_lat / (2.0 * sc.robot.max_accel)));
  PlanOutcome out;
  // A repair only grows the margin, which shrinks the safe space-time (blocked cells, safe
  // intervals and edges of a larger margin are subsets of a smaller one's): once an attempt has
  // no lattice path, no later one has, so the repairs stop there; a search stopped by its
  // expansion limit ends them too (that limit, not the check, is then the reason). After a failed
  // check the check stays the reason, with why the repair found nothing.
  auto give_up = [&](int attempt, NoPathReason reason, const std::string& message) {
    if (attempt == 0) {
      out.reason = reason;
      out.message = message;
    } else {
      out.reason = NoPathReason::kSafetyCheck;
      out.message += "; the repair with margin " + fmt_num(margin, 3) + " m found no path: " + message;
    }
  };
  for (int attempt = 0; attempt <= st.repairs; ++attempt, margin *= 2.0) {
    World w(sc, margin, dt);
    const auto t_search = std::chrono::steady_clock::now();
    const SearchResult r =
        st.algorithm == Algorithm::kSipp
            ? sipp_search(w, L, s_cell.x(), s_cell.y(), g_cell.x(), g_cell.y(), st.max_expansions, st.heuristic)
            : astar_search(w, L, s_cell.x(), s_cell.y(), g_cell.x(), g_cell.y(), st.max_expansions, st.heuristic);
    out.expansions += r.expansions;
    if (!r.found) {
      if (r.hit_limit) {
        give_up(attempt, NoPathReason::kExpansionLimit,
                "stopped after " + std::to_string(st.max_expansions) + " expansions");
      } else if (!statically_reachable(w, s_cell.x(), s_cell.y(), g_cell.x(), g_cell.y())) {
        give_up(attempt, NoPathReason::kBlocked,
                "the static map separates start and goal (with robot radius + safety distance + margin = " +
                    fmt_num(sc.robot.radius + sc.safety_m + margin, 3) + " m)");
      } else {
        give_up(attempt, NoPathReason::kHorizon,
                "moving obstacles block every way to the goal within the horizon of " + fmt_num(sc.horizon_s) + " s");
      }
      break;
    }
    Plan p;
    p.search_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_search).count();
    p.expansions = out.expansions;
    p.margin_m = margin;
    p.attempts = attempt + 1;
    // Reference: the lattice states (with waits) through their cells' centres, but the start and
    // the goal points in place of their cells' centres (no detour to a centre and back).
    std::vector<Eigen::Vector3d> ref;
    ref.emplace_back(sc.start_time, sc.start.x(), sc.start.y());
    for (std::size_t i = 0; i < r.states.size(); ++i) {
      const auto& s = r.states[i];
      const Eigen::Vector2d c = i == 0 ? sc.start : i + 1 == r.states.size() ? sc.goal : m.center(s[0], s[1]);
      // Arrival time of state i; departure is the next state's time minus its move steps.
      const double t_arr = w.time_of(s[2]);
      if (i > 0 || t_arr > ref.back()(0)) ref.emplace_back(std::max(t_arr, ref.back()(0) + 1e-6), c.x(), c.y());
      if (i + 1 < r.states.size()) {
        const auto& nx = r.states[i + 1];
        const int mv = (nx[0] != s[0] && nx[1] != s[1]) ? L.m_diag : L.m_straight;
        const double t_dep = w.time_of(nx[2] - mv);
        if (t_dep > ref.back()(0) + 1e-9) ref.emplace_back(t_dep, c.x(), c.y());
      }
      p.lattice.emplace_back(t_arr, m.center(s[0], s[1]).x(), m.center(s[0], s[1]).y());
    }
    if ((sc.goal - ref.back().tail<2>()).norm() > 1e-9) {
      ref.emplace_back(ref.back()(0) + (sc.goal - ref.back().tail<2>()).norm() / v_lat, sc.goal.x(), sc.goal.y());
    }
    p.lattice_arrival_time = ref.back()(0);
    double arrival = -1;
    p.trajectory = track(ref, sc.robot, sc.start_velocity, st.sample_dt, arrival);
    p.arrival_time = arrival;
    check_trajectory(sc, p);
    p.energy = p.length_m + sc.idle_weight * (p.arrival_time - sc.start_time);
    const bool safe = p.min_clearance_dynamic() >= sc.safety_m && p.min_clearance_static_m >= sc.safety_m &&
                      arrival > 0 && p.arrival_time <= sc.start_time + sc.horizon_s;
    if (!safe) {
      out.reason = NoPathReason::kSafetyCheck;
      out.message = "the acceleration-limited trajectory came within " +
                    fmt_num(std::min(p.min_clearance_dynamic(), p.min_clearance_static_m), 3) +
                    " m of an obstacle (safety distance " + fmt_num(sc.safety_m) + " m) with margin " +
                    fmt_num(margin, 3) + " m";
      continue;
    }
    p.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_begin).count();
    out.plan = std::move(p);
    break;
  }
  out.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_begin).count();
  if (out.plan) out.plan->planning_ms = out.planning_ms;
  return out;
}

Replanner::Replanner(Scenario scenario, PlannerSettings settings)
    : scenario_(std::move(scenario)), settings_(settings) {}

void Replanner::update_obstacles(std::vector<MovingObstacle> obstacles) { scenario_.obstacles = std::move(obstacles); }

PlanOutcome Replanner::replan(const Eigen::Vector2d& position, double t, const Eigen::Vector2d& velocity) {
  Scenario s = scenario_;
  s.horizon_s = std::max(1.0, scenario_.start_time + scenario_.horizon_s - t);
  s.start = position;
  s.start_time = t;
  s.start_velocity = velocity;
  return plan(s, settings_);
}

}  // namespace nav4d::planning
