/// @file
/// @brief Cairo drawing layer.
#include "nav4d/viz/canvas.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <optional>
#include <sstream>

#include "nav4d/core/atomic_file.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/parse.hpp"

namespace nav4d::viz {

struct Canvas::Op {
  std::function<void(cairo_t*)> f;
};

namespace {

void set(cairo_t* cr, Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

Rgb colormap(double u) {
  u = std::clamp(u, 0.0, 1.0);
  // A compact polynomial approximation of Google's Turbo colormap.
  const double r = 0.1357 + u * (4.5974 - u * (42.3277 - u * (130.5887 - u * (150.5666 - u * 58.1375))));
  const double g = 0.0914 + u * (2.1856 + u * (4.8052 - u * (14.0195 - u * (4.2109 + u * 2.7747))));
  const double b = 0.1067 + u * (12.5925 - u * (60.1097 - u * (109.0745 - u * (88.5066 - u * 26.8183))));
  return {std::clamp(r, 0.0, 1.0), std::clamp(g, 0.0, 1.0), std::clamp(b, 0.0, 1.0)};
}

Canvas::Canvas(int width, int height) : w_(width), h_(height) {
  if (width < 16 || height < 16 || width > 20000 || height > 20000) {
    throw InvalidArgument("canvas size " + std::to_string(width) + "x" + std::to_string(height) +
                          " is outside 16..20000 px");
  }
  ops_.push_back(std::make_shared<Op>(Op{[](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  }}));
}

Canvas::~Canvas() = default;

void Canvas::line(const std::vector<Eigen::Vector2d>& pts, Rgb c, double width, bool dashed) {
  if (pts.size() < 2) return;
  ops_.push_back(std::make_shared<Op>(Op{[pts, c, width, dashed](cairo_t* cr) {
    // A non-finite point breaks the line (a gap); coordinates far outside any page are clamped
    // so that Cairo's fixed-point path stays valid.
    cairo_new_path(cr);
    bool pen_down = false;
    for (const auto& p : pts) {
      if (!p.allFinite()) {
        pen_down = false;
        continue;
      }
      const double x = std::clamp(p.x(), -1e6, 1e6), y = std::clamp(p.y(), -1e6, 1e6);
      if (pen_down) {
        cairo_line_to(cr, x, y);
      } else {
        cairo_move_to(cr, x, y);
        pen_down = true;
      }
    }
    set(cr, c);
    cairo_set_line_width(cr, width);
    const double dash[2] = {4.0, 3.0};
    cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
    cairo_stroke(cr);
    cairo_set_dash(cr, dash, 0, 0);
  }}));
}

void Canvas::segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb c, double width, bool dashed) {
  line({a, b}, c, width, dashed);
}

void Canvas::dot(const Eigen::Vector2d& p, double radius, Rgb c) {
  ops_.push_back(std::make_shared<Op>(Op{[p, radius, c](cairo_t* cr) {
    cairo_new_path(cr);
    cairo_arc(cr, p.x(), p.y(), radius, 0, 2 * M_PI);
    set(cr, c);
    cairo_fill(cr);
  }}));
}

void Canvas::circle(const Eigen::Vector2d& p, double radius, Rgb c, double width, double fill_alpha) {
  ops_.push_back(std::make_shared<Op>(Op{[p, radius, c, width, fill_alpha](cairo_t* cr) {
    cairo_new_path(cr);
    cairo_arc(cr, p.x(), p.y(), radius, 0, 2 * M_PI);
    if (fill_alpha > 0) {
      set(cr, c, fill_alpha);
      cairo_fill_preserve(cr);
    }
    set(cr, c);
    cairo_set_line_width(cr, width);
    cairo_stroke(cr);
  }}));
}

void Canvas::rect(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, Rgb c, double fill_alpha) {
  ops_.push_back(std::make_shared<Op>(Op{[lo, hi, c, fill_alpha](cairo_t* cr) {
    cairo_new_path(cr);
    cairo_rectangle(cr, std::min(lo.x(), hi.x()), std::min(lo.y(), hi.y()), std::abs(hi.x() - lo.x()),
                    std::abs(hi.y() - lo.y()));
    set(cr, c, fill_alpha);
    cairo_fill(cr);
  }}));
}

void Canvas::arrow(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb c, double width, double head) {
  const Eigen::Vector2d d = b - a;
  const double len = d.norm();
  if (len < 1e-6) return;
  const Eigen::Vector2d u = d / len, n(-u.y(), u.x());
  const double hl = std::min(head, 0.6 * len + 2.0);
  const Eigen::Vector2d base = b - u * hl;
  segment(a, base + u * 0.5, c, width);
  const Eigen::Vector2d l = base + n * hl * 0.45, r = base - n * hl * 0.45;
  ops_.push_back(std::make_shared<Op>(Op{[b, l, r, c](cairo_t* cr) {
    cairo_new_path(cr);
    cairo_move_to(cr, b.x(), b.y());
    cairo_line_to(cr, l.x(), l.y());
    cairo_line_to(cr, r.x(), r.y());
    cairo_close_path(cr);
    set(cr, c);
    cairo_fill(cr);
  }}));
}

void Canvas::text(const Eigen::Vector2d& p, const std::string& s, double size, double align, Rgb c, bool bold) {
  ops_.push_back(std::make_shared<Op>(Op{[p, s, size, align, c, bold](cairo_t* cr) {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, s.c_str(), &ext);
    cairo_move_to(cr, p.x() - align * ext.x_advance, p.y());
    set(cr, c);
    cairo_show_text(cr, s.c_str());
    cairo_new_path(cr);
  }}));
}

void Canvas::legend(const Eigen::Vector2d& p, const std::vector<LegendEntry>& entries) {
  const double row = 16, w = 200;
  rect(p, p + Eigen::Vector2d(w, row * static_cast<double>(entries.size()) + 8), Rgb{1, 1, 1}, 0.85);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double y = p.y() + 12 + row * static_cast<double>(i);
    const auto& e = entries[i];
    const Eigen::Vector2d a(p.x() + 6, y - 4), b(p.x() + 30, y - 4);
    if (e.kind == 'd')
      dot((a + b) / 2, 3.0, e.color);
    else if (e.kind == 'a')
      arrow(a, b, e.color, 1.5, 6);
    else
      segment(a, b, e.color, 2.0);
    text({p.x() + 36, y}, e.label, 10.5);
  }
}

void Canvas::replay(cairo_t* cr) const {
  for (const auto& op : ops_) op->f(cr);
}

std::optional<std::string> pdf_creation_date() {
  // A malformed value is an error, as the convention asks.
  const char* env = std::getenv("SOURCE_DATE_EPOCH");
  if (env == nullptr) return std::nullopt;
  const std::optional<std::int64_t> seconds = parse_int64(env);
  if (!seconds || *seconds < 0 || *seconds > 253402300799LL) {
    throw InvalidArgument("SOURCE_DATE_EPOCH = '" + std::string(env) +
                          "': expected whole seconds since 1970-01-01 UTC, up to 253402300799 (year 9999)");
  }
  const auto t = static_cast<std::time_t>(*seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return std::string(buf);
}

void Canvas::save(const std::filesystem::path& file) const {
  const std::string ext = file.extension().string();
  std::string bytes;
  cairo_surface_t* surface = nullptr;
  if (ext == ".svg") {
    surface = cairo_svg_surface_create_for_stream(append, &bytes, w_, h_);
  } else if (ext == ".pdf") {
    const std::optional<std::string> date = pdf_creation_date();
    surface = cairo_pdf_surface_create_for_stream(append, &bytes, w_, h_);
    if (date) {
      cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATE_DATE, date->c_str());
      cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_MOD_DATE, date->c_str());
    }
  } else if (ext == ".png") {
    surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w_, h_);
  } else {
    throw InvalidArgument("picture '" + file.string() + "': extension must be .svg, .pdf or .png");
  }
  cairo_t* cr = cairo_create(surface);
  replay(cr);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  if (ext == ".png") cairo_surface_write_to_png_stream(surface, append, &bytes);
  cairo_surface_finish(surface);
  const cairo_status_t status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS || bytes.empty()) {
    throw IoError("cannot render '" + file.string() + "': " + cairo_status_to_string(status));
  }
  write_file_atomically(
      file, [&](std::ostream& os) { os.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); }, true);
}

Axes::Axes(Eigen::Vector4d box_px, Eigen::Vector2d x_range, Eigen::Vector2d y_range)
    : box_(box_px), xr_(drawable_range(x_range.x(), x_range.y())), yr_(drawable_range(y_range.x(), y_range.y())) {
  sx_ = (box_(2) - box_(0)) / (xr_.y() - xr_.x());
  sy_ = (box_(3) - box_(1)) / (yr_.y() - yr_.x());
}

Axes Axes::equal(Eigen::Vector4d box, Eigen::Vector2d xr, Eigen::Vector2d yr) {
  double wx = std::max(1e-6, xr.y() - xr.x()), wy = std::max(1e-6, yr.y() - yr.x());
  const double s = std::min((box(2) - box(0)) / wx, (box(3) - box(1)) / wy);
  const double cx = 0.5 * (xr.x() + xr.y()), cy = 0.5 * (yr.x() + yr.y());
  wx = (box(2) - box(0)) / s;
  wy = (box(3) - box(1)) / s;
  return Axes(box, {cx - wx / 2, cx + wx / 2}, {cy - wy / 2, cy + wy / 2});
}

Eigen::Vector2d Axes::px(double x, double y) const {
  return {box_(0) + (x - xr_.x()) * sx_, box_(3) - (y - yr_.x()) * sy_};
}

void Axes::draw(Canvas& c, const std::string& x_label, const std::string& y_label, const std::string& title) const {
  const Eigen::Vector2d bl(box_(0), box_(3)), br(box_(2), box_(3)), tl(box_(0), box_(1)), tr(box_(2), box_(1));
  c.line({tl, bl, br, tr, tl}, colors::kBlack, 1.0);
  for (double v : nice_ticks(xr_.x(), xr_.y())) {
    const Eigen::Vector2d p = px(v, yr_.x());
    c.segment(p, p + Eigen::Vector2d(0, 4), colors::kBlack);
    c.segment({p.x(), box_(1)}, {p.x(), box_(3)}, Rgb{0.9, 0.9, 0.9}, 0.5);
    c.text(p + Eigen::Vector2d(0, 15), tick_label(v), 9.5, 0.5);
  }
  for (double v : nice_ticks(yr_.x(), yr_.y())) {
    const Eigen::Vector2d p = px(xr_.x(), v);
    c.segment(p, p - Eigen::Vector2d(4, 0), colors::kBlack);
    c.segment({box_(0), p.y()}, {box_(2), p.y()}, Rgb{0.9, 0.9, 0.9}, 0.5);
    c.text(p + Eigen::Vector2d(-6, 3.5), tick_label(v), 9.5, 1.0);
  }
  c.text({0.5 * (box_(0) + box_(2)), box_(3) + 32}, x_label, 11, 0.5);
  c.text({box_(0) - 48, box_(1) - 8}, y_label, 11, 0.0);
  if (!title.empty()) c.text({0.5 * (box_(0) + box_(2)), box_(1) - 10}, title, 12.5, 0.5, colors::kBlack, true);
}

Eigen::Vector2d drawable_range(double lo, double hi) {
  if (!std::isfinite(lo) && !std::isfinite(hi)) return {0.0, 1.0};
  if (!std::isfinite(lo)) lo = hi;
  if (!std::isfinite(hi)) hi = lo;
  if (lo > hi) std::swap(lo, hi);
  // A span below a millionth of the magnitude cannot be told apart on a picture (nor by a 4-digit
  // tick label): Gamma of a walk at SI c spans one unit in the last place of 1. Such a range is
  // drawn as constant, widened around its centre by half a unit or 5 % of the magnitude.
  const double mag = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo > 1e-6 * mag && hi - lo > 0.0) return {lo, hi};
  const double centre = lo + 0.5 * (hi - lo);
  const double half = std::max(0.5, 0.05 * std::abs(centre));
  if (!std::isfinite(centre - half) || !std::isfinite(centre + half)) return {-1e300, 1e300};
  return {centre - half, centre + half};
}

std::vector<double> nice_ticks(double lo, double hi, int n) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || !std::isfinite(hi - lo)) return out;
  const int want = std::clamp(n, 1, 50);
  const double raw = (hi - lo) / want;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  double step = decade;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * decade >= raw) {
      step = m * decade;
      break;
    }
  }
  // Ticks by index (k * step), never by repeated addition: a step below the spacing of doubles
  // at lo would never advance. The count is bounded by construction; the cap guards rounding.
  // A step within a few units in the last place of the values cannot separate ticks.
  const double mag = std::max(std::abs(lo), std::abs(hi));
  if (!(step > 8.0 * (std::nextafter(mag, INFINITY) - mag))) return out;
  const double k0 = std::ceil(lo / step), k1 = std::floor(hi / step + 1e-9);
  if (!(k1 >= k0) || k1 - k0 > 4.0 * want + 4.0) return out;
  const int count = static_cast<int>(k1 - k0);
  for (int i = 0; i <= count; ++i) {
    const double v = (k0 + i) * step;
    out.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return out;
}

std::string tick_label(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

std::string base64(const std::string& in) {
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const auto byte = [&](std::size_t j) { return static_cast<unsigned>(static_cast<unsigned char>(in[j])); };
    const unsigned v = (byte(i) << 16U) | (byte(i + 1) << 8U) | byte(i + 2);
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += tbl[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned>(static_cast<unsigned char>(in[i])) << 16U;
    if (i + 1 < in.size()) v |= static_cast<unsigned>(static_cast<unsigned char>(in[i + 1])) << 8U;
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += i + 1 < in.size() ? tbl[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace nav4d::viz
