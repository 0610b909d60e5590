/// @file
/// @brief A small drawing layer over Cairo: a canvas that renders to SVG, PDF or PNG (chosen by
/// the file extension and written atomically), data-to-pixel axes with ticks and labels, lines,
/// dots, arrows, text and legends. Every picture of nav4d is drawn through it.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

typedef struct _cairo cairo_t;
typedef struct _cairo_surface cairo_surface_t;

namespace nav4d::viz {

struct Rgb {
  double r = 0, g = 0, b = 0;
};
namespace colors {
inline constexpr Rgb kBlack{0, 0, 0};
inline constexpr Rgb kRed{0.85, 0.1, 0.1};
inline constexpr Rgb kBlue{0.1, 0.3, 0.7};    ///< velocity arrows
inline constexpr Rgb kYellow{1.0, 0.8, 0.0};  ///< highlight: top speed (as in the paper)
inline constexpr Rgb kGrey{0.6, 0.6, 0.6};
inline constexpr Rgb kGreen{0.1, 0.55, 0.2};
inline constexpr Rgb kSchlingel{9 / 255.0, 60 / 255.0, 134 / 255.0};  ///< the paper's axis blue
}  // namespace colors

/// Turbo-like colour for u in [0, 1] (time colouring).
[[nodiscard]] Rgb colormap(double u);

/// A picture being drawn. Pixel coordinates: x right, y down, origin top-left.
class Canvas {
 public:
  Canvas(int width, int height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  [[nodiscard]] int width() const { return w_; }
  [[nodiscard]] int height() const { return h_; }
  void line(const std::vector<Eigen::Vector2d>& pts, Rgb c, double width = 1.0, bool dashed = false);
  void segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb c, double width = 1.0, bool dashed = false);
  void dot(const Eigen::Vector2d& p, double radius, Rgb c);
  void circle(const Eigen::Vector2d& p, double radius, Rgb c, double width = 1.0, double fill_alpha = 0.0);
  void rect(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, Rgb c, double fill_alpha = 1.0);
  /// An arrow from a to b with a filled head (head length in px).
  void arrow(const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgb c, double width = 1.2, double head = 7.0);
  /// Text with its anchor at p: align 0 left, 0.5 centre, 1 right (horizontal); baseline at p.
  void text(const Eigen::Vector2d& p, const std::string& s, double size = 11.0, double align = 0.0,
            Rgb c = colors::kBlack, bool bold = false);
  /// A legend box at the top-left corner `p`: one line per (colour, label, kind) with kind
  /// 'l' line, 'd' dot, 'a' arrow.
  struct LegendEntry {
    Rgb color;
    std::string label;
    char kind = 'l';
  };
  void legend(const Eigen::Vector2d& p, const std::vector<LegendEntry>& entries);
  /// Writes the picture: .svg, .pdf or .png by extension, atomically. Throws IoError.
  void save(const std::filesystem::path& file) const;

 private:
  struct Op;
  int w_, h_;
  std::vector<std::shared_ptr<Op>> ops_;  // replayed onto the surface of the chosen format
  void replay(cairo_t* cr) const;
};

/// Maps a data rectangle to a pixel rectangle of a canvas and draws axes with ticks and labels.
class Axes {
 public:
  /// Pixel box (left, top, right, bottom) and data range.
  Axes(Eigen::Vector4d box_px, Eigen::Vector2d x_range, Eigen::Vector2d y_range);
  /// Same scale on both axes (metres in plan views), centred in the box.
  static Axes equal(Eigen::Vector4d box_px, Eigen::Vector2d x_range, Eigen::Vector2d y_range);
  [[nodiscard]] Eigen::Vector2d px(double x, double y) const;
  [[nodiscard]] Eigen::Vector2d px(const Eigen::Vector2d& p) const { return px(p.x(), p.y()); }
  /// Pixels per data unit along x (and y).
  [[nodiscard]] double sx() const { return sx_; }
  [[nodiscard]] double sy() const { return sy_; }
  void draw(Canvas& c, const std::string& x_label, const std::string& y_label, const std::string& title = "") const;

 private:
  Eigen::Vector4d box_;
  Eigen::Vector2d xr_, yr_;
  double sx_ = 1, sy_ = 1;
};

/// A data range an axis can be drawn over: finite, ordered and wider than the resolution of its
/// values (an empty, constant or sub-resolution range is widened around its centre by
/// max(0.5, 5 % of the magnitude); infinite ends are dropped). Axes applies it to both ranges.
[[nodiscard]] Eigen::Vector2d drawable_range(double lo, double hi);
/// "Nice" tick values covering [lo, hi] (about n of them, n capped at 50; at most 4n + 5 for any
/// range; none for an empty or non-finite one).
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, int n = 6);
/// Short number formatting for tick labels.
[[nodiscard]] std::string tick_label(double v);

/// Base64 of bytes (for self-contained HTML).
[[nodiscard]] std::string base64(const std::string& bytes);

/// The creation date PDFs carry: SOURCE_DATE_EPOCH (whole seconds since 1970 UTC, the
/// reproducible-builds convention) as ISO 8601 ("2023-11-14T22:13:20Z"), or none when it is
/// unset (Cairo then writes the current time). Throws InvalidArgument when it is malformed.
[[nodiscard]] std::optional<std::string> pdf_creation_date();

}  // namespace nav4d::viz
