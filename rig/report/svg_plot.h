#pragma once
// Small SVG plotting for reports: line plots with axes, ticks and a legend, flag strips on a
// time axis, and box-and-strip plots of distributions. Pure string generation: the same input
// gives byte-identical SVG (fixed number formatting, no clocks, no randomness), so a report can
// be diffed. Every drawn series carries `data-run` and `data-source` attributes naming the run
// and the file column it came from.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rig/io/xml_text.h"

namespace rig::report {

/// Shortest round-trip-safe text for a number at `significant` digits ("%.*g", C locale);
/// "nan"/"inf" for non-finite values.
std::string format_number(double v, int significant = 6);

/// Escapes &, <, >, " and ' for XML/HTML text and attribute values (rig/io/xml_text.h).
using io::xml_escape;

/// A fixed colour for well-known series names (truth, the pipelines), else one from a palette
/// chosen by `index`.
std::string series_colour(const std::string& name, std::size_t index);

/// Axis ticks at 1, 2 or 5 times a power of ten covering [lo, hi] with about `target` ticks.
struct Ticks {
  std::vector<double> values;
  double step = 0.0;
};
Ticks nice_ticks(double lo, double hi, int target = 6);
/// Decade ticks (10^k) covering [lo, hi], lo > 0.
Ticks log_ticks(double lo, double hi);

/// Indices of the points to draw so that `buckets` columns each keep their first, smallest and
/// largest y (in x order): a line drawn through them looks like the full series at that width.
/// Returns every index when the series is short enough.
std::vector<std::size_t> minmax_decimate(const std::vector<double>& y, std::size_t buckets);

enum class AxisScale { kLinear, kLog10 };

struct Series {
  std::string name;          ///< legend text
  std::vector<double> x, y;  ///< same length
  std::string source;        ///< e.g. "estimates_hikz.csv:px"
  std::string run_id;        ///< run the data came from
  bool dashed = false;
};

/// A shaded interval of the x axis (a scenario step), its edges drawn as thin lines.
struct Band {
  double x0 = 0.0, x1 = 0.0;
  std::string label;
};

/// A labelled point drawn over the series (a path's start and end).
struct Marker {
  double x = 0.0, y = 0.0;
  std::string label;
  std::string colour = "#000000";
  bool filled = true;  ///< filled circle, else a ring
};

/// Drops the points of a polyline (pixel coordinates) that lie within `tolerance_px` of the
/// line through the points kept around them (Ramer-Douglas-Peucker): the drawn line moves by
/// less than the tolerance, a peak stays. Returns the kept indices, first and last included.
std::vector<std::size_t> simplify_polyline(const std::vector<std::pair<double, double>>& points,
                                           double tolerance_px);

/// Whether positive values from lo to hi (lo > 0) span more than a decade: such an axis is drawn
/// on a log scale, where a 5 mm and a 2.5 m distribution are both readable.
bool spans_decades(double lo, double hi);

struct LinePlot {
  std::string id;  ///< element id, unique in the report
  std::string title;
  std::string x_label, y_label;
  AxisScale y_scale = AxisScale::kLinear;
  std::vector<Series> series;
  std::vector<Band> bands;
  /// Series whose y-span exceeds this multiple of the median span of all series are drawn
  /// clipped to the others' range and marked "(clipped)" in the legend, so that one diverging
  /// estimate (the bare strapdown) does not flatten every other line. 0 disables clipping.
  double clip_span_ratio = 20.0;
  std::optional<std::pair<double, double>> x_range;  ///< default: the data's
  std::optional<std::pair<double, double>> y_range;  ///< linear axis only; default: the data's
  std::size_t max_points_per_series = 800;
  /// After the min/max decimation, drop points within this many pixels of the line through
  /// their neighbours (simplify_polyline); 0 keeps every decimated point.
  double simplify_px = 0.0;
  /// Log axis only: the axis spans at most this many decades below the largest value (values
  /// further down, an error's exact zero at the start, leave the bottom); 0: no limit.
  double log_decades = 0.0;
  /// Same pixel size for a unit of x and of y (a top-down path); the data are centred.
  bool equal_aspect = false;
  std::vector<Marker> markers;
  /// Colour of series k when colours[k] is set (non-empty), else series_colour(name, k).
  std::vector<std::string> colours;
  int width = 760, height = 300;
};

/// The largest number of points one series of `plot` is drawn with (every polyline of the
/// series together): 3 per decimation bucket plus the last.
std::size_t max_drawn_points(const LinePlot& plot);

/// Renders a standalone `<svg>` element (with xmlns, usable both inline in HTML and as a file).
std::string render_line_plot(const LinePlot& plot);

/// Rows of on/off intervals on a shared time axis (zero-velocity, yaw correction flags).
struct FlagRow {
  std::string name;
  std::vector<std::pair<double, double>> intervals;  ///< [t_on, t_off], seconds
  std::string source;
  std::string run_id;
};
struct FlagStrips {
  std::string id, title, x_label = "t [s]";
  double x_min = 0.0, x_max = 1.0;
  std::vector<FlagRow> rows;
  int width = 760, row_height = 16;
};
std::string render_flag_strips(const FlagStrips& strips);

/// Turns a 0/1 sample sequence into [on, off] intervals (off = the time of the first 0 after a
/// run of 1s, or the last time).
std::vector<std::pair<double, double>> flag_intervals(const std::vector<double>& t,
                                                      const std::vector<double>& flag);

/// One box of a box plot: whiskers p05-p95, box p25-p75, a line at the median, and every value
/// drawn as a point (jittered deterministically by index).
struct BoxGroup {
  std::string name;
  double p05 = 0, p25 = 0, median = 0, p75 = 0, p95 = 0;
  std::vector<double> values;
  std::vector<std::string> run_ids;  ///< one per value
  std::string source;                ///< the record field the values are
};
struct BoxPlot {
  std::string id, title, y_label;
  AxisScale y_scale = AxisScale::kLinear;  ///< log: non-positive values are not drawn
  std::vector<BoxGroup> groups;
  int width = 760, height = 280;
};
std::string render_box_plot(const BoxPlot& plot);

}  // namespace rig::report
