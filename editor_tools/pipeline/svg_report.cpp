#include "svg_report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>
#include <vector>

namespace romface::pipeline {
namespace {

const char* const kAxisName[3] = {"x", "y", "z"};
const char* const kAxisColour[3] = {"#c0392b", "#218c3c", "#1f5fb4"};
const char* const kBandColour[3] = {"#f4d3cf", "#cfead6", "#d3e0f3"};

// Layout, in px.
constexpr double kMargin = 24;
constexpr double kNameWidth = 190;
constexpr double kRestWidth = 170;
constexpr double kBarWidth = 190;
constexpr double kBarLabelWidth = 96;
constexpr double kAxisColumn = kBarWidth + kBarLabelWidth;
constexpr double kRowHeight = 20;
constexpr double kPageWidth = kMargin * 2 + kNameWidth + kRestWidth + 3 * kAxisColumn;
constexpr int kPanelColumns = 4;
constexpr double kPanelGap = 14;
constexpr double kPanelWidth =
    (kPageWidth - 2 * kMargin - (kPanelColumns - 1) * kPanelGap) / kPanelColumns;
constexpr double kStripHeight = 30;
constexpr double kPanelTitle = 18;
constexpr double kPanelHeight = kPanelTitle + 3 * kStripHeight + 16;
constexpr double kStripLabel = 14;  // left gutter of a strip for its axis letter

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // Control characters are not allowed in XML 1.0.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t') out += '?';
        else out += c;
    }
  }
  return out;
}

std::string num(double value, int decimals = 1) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  std::string s = text;
  if (s[0] == '-' && std::stod(s) == 0.0) s.erase(0, 1);  // no "-0.0"
  return s;
}

std::string signed_num(double value, int decimals) {
  const std::string s = num(value, decimals);
  if (s[0] == '-') return "\u2212" + s.substr(1);  // a real minus sign reads better
  return (std::stod(s) == 0.0 ? "" : "+") + s;
}

// Smallest step x 10^k >= value, steps 1, 2, 5 (coarse: the shared range scale) or 1, 1.5, 2, 3,
// 4, 5, 6, 8 (fine: a panel's own scale, so its data fills the panel).
double nice_ceiling(double value, bool fine = false) {
  if (!(value > 0) || !std::isfinite(value)) return 1;
  const double power = std::pow(10.0, std::floor(std::log10(value)));
  static const double kCoarse[] = {1, 2, 5, 10};
  static const double kFine[] = {1, 1.5, 2, 3, 4, 5, 6, 8, 10};
  const double* steps = fine ? kFine : kCoarse;
  const size_t count = fine ? std::size(kFine) : std::size(kCoarse);
  for (size_t i = 0; i < count; ++i)
    if (steps[i] * power >= value * (1 - 1e-9)) return steps[i] * power;
  return 10 * power;
}

// Decimals that show a value of magnitude `scale` with about 2 significant digits.
int decimals_for(double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) return 1;  // the cast below needs a finite log
  const int d = 1 - static_cast<int>(std::floor(std::log10(scale)));
  return std::clamp(d, 0, 6);
}

bool contains(const std::string& lower, const char* word) {
  return lower.find(word) != std::string::npos;
}

const std::vector<std::string>& region_order() {
  static const std::vector<std::string> order = {
      "Head (rigid)", "Brows & forehead", "Eyes",       "Nose",
      "Cheeks",       "Mouth & lips",     "Jaw & chin", "Other"};
  return order;
}

struct Svg {
  std::string text;
  void add(const std::string& s) {
    text += s;
    text += '\n';
  }
  void label(double x, double y, const std::string& content, const char* cls,
             const char* anchor = "start") {
    add("<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" class=\"" + cls + "\" text-anchor=\"" +
        anchor + "\">" + content + "</text>");
  }
  void rect(double x, double y, double w, double h, const char* fill,
            const std::string& extra = "") {
    add("<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(w, 0.0)) +
        "\" height=\"" + num(std::max(h, 0.0)) + "\" fill=\"" + fill + "\"" + extra + "/>");
  }
  void line(double x1, double y1, double x2, double y2, const char* cls) {
    add("<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" +
        num(y2) + "\" class=\"" + cls + "\"/>");
  }
};

struct Group {
  std::string region;
  std::vector<size_t> markers;
};

std::vector<Group> group_markers(const std::vector<ReportMarker>& markers) {
  size_t matched = 0;
  for (const ReportMarker& marker : markers) matched += marker_region(marker.name).empty() ? 0 : 1;
  // Group only when the names suggest regions for most markers.
  if (matched * 2 < markers.size()) {
    Group all{"Markers", {}};
    for (size_t i = 0; i < markers.size(); ++i) all.markers.push_back(i);
    return {all};
  }
  std::vector<Group> groups;
  for (const std::string& region : region_order()) {
    Group group{region, {}};
    for (size_t i = 0; i < markers.size(); ++i) {
      std::string r = marker_region(markers[i].name);
      if (r.empty()) r = "Other";
      if (r == region) group.markers.push_back(i);
    }
    if (!group.markers.empty()) groups.push_back(group);
  }
  return groups;
}

// One axis bar of the range table: min..max relative to rest on [-scale, +scale], a rest tick.
void range_bar(Svg& svg, double x, double y, double scale, int axis, double low, double high,
               int decimals) {
  const double centre = x + kBarWidth / 2;
  const double unit = (kBarWidth / 2) / scale;
  svg.rect(x, y + 5, kBarWidth, kRowHeight - 10, "#f2f2f2");
  const double left = centre + std::max(low, -scale) * unit;
  const double right = centre + std::min(high, scale) * unit;
  svg.rect(left, y + 5, std::max(right - left, 1.0), kRowHeight - 10, kAxisColour[axis],
           " fill-opacity=\"0.75\"");
  svg.line(centre, y + 2, centre, y + kRowHeight - 2, "rest");
  svg.label(x + kBarWidth + 6, y + 14,
            signed_num(low, decimals) + " / " + signed_num(high, decimals), "small");
}

// Points of a strip's trajectory, decimated to at most 2 per pixel column (min and max, in time
// order), with gaps where the marker is missing.
std::string trajectory_path(const ReportTake& take, size_t marker_count, size_t marker, int axis,
                            double x, double width, double mid_y, double unit, double limit) {
  const size_t frames = take.times.size();
  if (frames == 0) return "";
  const double t0 = take.times.front();
  const double span = std::max(take.times.back() - t0, 1e-9);
  const size_t columns = std::max<size_t>(1, static_cast<size_t>(width));
  std::string d;
  bool pen_down = false;
  size_t frame = 0;
  auto point = [&](double t, double value) {
    const double px = x + (t - t0) / span * width;
    const double py = mid_y - std::clamp(value, -limit, limit) * unit;
    d += (pen_down ? " L" : " M") + num(px) + " " + num(py);
    pen_down = true;
  };
  for (size_t column = 0; column < columns && frame < frames; ++column) {
    const double column_end =
        t0 + span * static_cast<double>(column + 1) / static_cast<double>(columns);
    double low = INFINITY, high = -INFINITY, t_low = 0, t_high = 0;
    bool gap = false;
    for (; frame < frames && (take.times[frame] <= column_end || column + 1 == columns); ++frame) {
      const double v =
          take.offsets[(frame * marker_count + marker) * 3 + static_cast<size_t>(axis)];
      if (!std::isfinite(v)) {
        gap = true;
        continue;
      }
      if (v < low) {
        low = v;
        t_low = take.times[frame];
      }
      if (v > high) {
        high = v;
        t_high = take.times[frame];
      }
    }
    if (gap && !(low <= high)) pen_down = false;
    if (!(low <= high)) continue;
    if (t_low <= t_high) {
      point(t_low, low);
      if (t_high != t_low) point(t_high, high);
    } else {
      point(t_high, high);
      point(t_low, low);
    }
    if (gap) pen_down = false;
  }
  return d;
}

// The page being drawn: the body's elements and the y of the next one.
struct Page {
  Svg body;
  double y = kMargin;
  std::string units;  // escaped
};

// One scale for every range bar, so bars compare across markers and axes.
double range_scale(const std::vector<ReportMarker>& markers) {
  double extent = 0;
  for (const ReportMarker& marker : markers)
    for (int axis = 0; axis < 3; ++axis)
      extent = std::max(
          {extent, marker.rest[axis] - marker.min[axis], marker.max[axis] - marker.rest[axis]});
  return nice_ceiling(extent);
}

// The title and the take's facts.
void title_block(Page& page, const ReportInput& input) {
  Svg& body = page.body;
  body.label(kMargin, page.y + 16, "Performance profile: " + escape(input.title), "title");
  page.y += 26;
  std::string facts = std::to_string(input.markers.size()) + " markers \u00b7 units " + page.units;
  if (input.rate_hz > 0)
    facts +=
        " \u00b7 " + num(input.rate_hz, input.rate_hz == std::floor(input.rate_hz) ? 0 : 2) + " Hz";
  std::string stable;
  for (const ReportMarker& marker : input.markers)
    if (marker.stable) stable += (stable.empty() ? "" : ", ") + escape(marker.name);
  facts += " \u00b7 head stabilisation: " + (stable.empty() ? std::string("none") : stable);
  body.label(kMargin, page.y + 12, facts, "note");
  page.y += 30;
}

// Section 1: ranges, a row of three axis bars per marker, by group.
void range_section(Page& page, const std::vector<ReportMarker>& markers,
                   const std::vector<Group>& groups) {
  const double scale = range_scale(markers);
  const int decimals = decimals_for(scale / 10);
  const std::string& units = page.units;
  Svg& body = page.body;
  double& y = page.y;
  body.label(kMargin, y + 14, "Range of motion per marker", "heading");
  y += 22;
  body.label(
      kMargin, y + 12,
      "Each bar spans min\u2026max of one axis relative to the rest pose (black tick = rest). "
      "All bars share one scale, \u00b1" +
          num(scale, decimals_for(scale)) + " " + units + "; the numbers are min / max minus rest.",
      "note");
  y += 24;
  const double axes_x = kMargin + kNameWidth + kRestWidth;
  // Column headers with the scale.
  body.label(kMargin, y + 14, "marker", "colhead");
  body.label(kMargin + kNameWidth, y + 14, "rest x, y, z (" + units + ")", "colhead");
  for (int axis = 0; axis < 3; ++axis) {
    const double x = axes_x + axis * kAxisColumn;
    body.label(x + kBarWidth / 2, y + 14, std::string(kAxisName[axis]) + " (" + units + ")",
               "colhead", "middle");
    body.label(x, y + 28, "\u2212" + num(scale, decimals_for(scale)), "small", "start");
    body.label(x + kBarWidth / 2, y + 28, "0", "small", "middle");
    body.label(x + kBarWidth, y + 28, "+" + num(scale, decimals_for(scale)), "small", "end");
    body.label(x + kBarWidth + 6, y + 28, "min / max", "small");
  }
  y += 34;
  for (const Group& group : groups) {
    body.rect(kMargin, y, kPageWidth - 2 * kMargin, kRowHeight + 2, "#e9edf2");
    body.label(kMargin + 6, y + 15, escape(group.region), "group");
    y += kRowHeight + 4;
    size_t row = 0;
    for (const size_t index : group.markers) {
      const ReportMarker& marker = markers[index];
      if (row++ % 2 == 1) body.rect(kMargin, y, kPageWidth - 2 * kMargin, kRowHeight, "#fafafa");
      body.label(
          kMargin + 6, y + 14,
          escape(marker.name) + (marker.stable ? " <tspan class=\"tag\">stable</tspan>" : ""),
          "name");
      body.label(kMargin + kNameWidth, y + 14,
                 num(marker.rest[0], decimals) + ", " + num(marker.rest[1], decimals) + ", " +
                     num(marker.rest[2], decimals),
                 "small");
      for (int axis = 0; axis < 3; ++axis)
        range_bar(body, axes_x + axis * kAxisColumn, y, scale, axis,
                  marker.min[axis] - marker.rest[axis], marker.max[axis] - marker.rest[axis],
                  decimals);
      y += kRowHeight;
    }
    y += 8;
  }
}

// The heading, the note and the axis legend of the trajectory section.
void trajectory_heading(Page& page, const ReportTake& take, double duration) {
  Svg& body = page.body;
  double& y = page.y;
  y += 16;
  body.label(kMargin, y + 14, "Trajectories: " + escape(take.name), "heading");
  y += 22;
  body.label(kMargin, y + 12,
             "Cleaned position minus rest over time (" + num(duration, 1) + " s, " +
                 std::to_string(take.times.size()) +
                 " frames), per axis; the shaded band is the profile's min\u2026max. "
                 "Each panel has its own scale (top right).",
             "note");
  y += 18;
  double legend_x = kMargin;
  for (int axis = 0; axis < 3; ++axis) {
    body.rect(legend_x, y + 4, 18, 10, kBandColour[axis]);
    body.line(legend_x, y + 9, legend_x + 18, y + 9,
              (std::string("trace") + kAxisName[axis]).c_str());
    body.label(legend_x + 24, y + 13, kAxisName[axis], "small");
    legend_x += 50;
  }
  body.label(
      legend_x + 10, y + 13,
      "\u201cN% out\u201d (red, top of a panel): share of frames outside the profile's range",
      "small");
  y += 22;
}

// A panel's scale (the band and the data fit) and how many frames the marker is seen in, and
// outside the profile's range in.
struct PanelExtent {
  double limit = 0;
  size_t outside = 0;
  size_t present = 0;
};

PanelExtent panel_extent(const ReportTake& take, size_t marker_count, size_t marker,
                         const ReportMarker& m) {
  PanelExtent e;
  for (int axis = 0; axis < 3; ++axis)
    e.limit = std::max({e.limit, m.rest[axis] - m.min[axis], m.max[axis] - m.rest[axis]});
  for (size_t f = 0; f < take.times.size(); ++f) {
    bool out = false, seen = false;
    for (int axis = 0; axis < 3; ++axis) {
      const double v = take.offsets[(f * marker_count + marker) * 3 + static_cast<size_t>(axis)];
      if (!std::isfinite(v)) continue;
      seen = true;
      e.limit = std::max(e.limit, std::fabs(v));
      const double tolerance = 1e-6 * (1 + std::fabs(m.rest[axis]));
      if (v < m.min[axis] - m.rest[axis] - tolerance || v > m.max[axis] - m.rest[axis] + tolerance)
        out = true;
    }
    e.present += seen ? 1 : 0;
    e.outside += out ? 1 : 0;
  }
  return e;
}

// One marker's panel at (px, py): three strips, each the profile's band and the trajectory.
void trajectory_panel(Svg& body, const ReportTake& take, size_t marker_count, size_t marker,
                      const ReportMarker& m, double px, double py, double duration,
                      const std::string& units) {
  const PanelExtent extent = panel_extent(take, marker_count, marker, m);
  const double panel_scale = nice_ceiling(std::max(extent.limit, 1e-6), true);
  body.rect(px, py, kPanelWidth, kPanelHeight, "#ffffff", " stroke=\"#d0d4da\"");
  body.label(px + 6, py + 13, escape(m.name), "name");
  body.label(px + kPanelWidth - 6, py + 13,
             "\u00b1" + num(panel_scale, decimals_for(panel_scale)) + " " + units, "small", "end");
  if (extent.outside > 0 && extent.present > 0) {
    const double share =
        100.0 * static_cast<double>(extent.outside) / static_cast<double>(extent.present);
    body.label(px + kPanelWidth - 70, py + 13, num(share, share < 10 ? 1 : 0) + "% out", "warn",
               "end");
  }
  const double sx = px + kStripLabel;
  const double sw = kPanelWidth - kStripLabel - 6;
  for (int axis = 0; axis < 3; ++axis) {
    const double top = py + kPanelTitle + axis * kStripHeight;
    const double mid = top + kStripHeight / 2;
    const double unit = (kStripHeight / 2 - 2) / panel_scale;
    body.label(px + 4, mid + 4, kAxisName[axis], "axis");
    const double band_top = mid - (m.max[axis] - m.rest[axis]) * unit;
    const double band_bottom = mid - (m.min[axis] - m.rest[axis]) * unit;
    body.rect(sx, band_top, sw, std::max(band_bottom - band_top, 0.8), kBandColour[axis]);
    body.line(sx, mid, sx + sw, mid, "zero");
    const std::string d =
        trajectory_path(take, marker_count, marker, axis, sx, sw, mid, unit, panel_scale);
    if (!d.empty())
      body.add("<path class=\"trajectory trace" + std::string(kAxisName[axis]) + "\" d=\"" +
               d.substr(1) + "\"/>");
  }
  const double bottom = py + kPanelTitle + 3 * kStripHeight;
  body.label(sx, bottom + 11, "0 s", "tiny");
  body.label(sx + sw, bottom + 11, num(duration, 1) + " s", "tiny", "end");
}

// Section 2: trajectories, a grid of panels per group.
void trajectory_section(Page& page, const ReportTake& take,
                        const std::vector<ReportMarker>& markers,
                        const std::vector<Group>& groups) {
  const double duration = take.times.back() - take.times.front();
  trajectory_heading(page, take, duration);
  Svg& body = page.body;
  double& y = page.y;
  const size_t marker_count = markers.size();
  for (const Group& group : groups) {
    body.rect(kMargin, y, kPageWidth - 2 * kMargin, kRowHeight + 2, "#e9edf2");
    body.label(kMargin + 6, y + 15, escape(group.region), "group");
    y += kRowHeight + 8;
    for (size_t slot = 0; slot < group.markers.size(); ++slot) {
      const size_t marker = group.markers[slot];
      const double px =
          kMargin + static_cast<double>(slot % kPanelColumns) * (kPanelWidth + kPanelGap);
      const double py = y + static_cast<double>(slot / kPanelColumns) * (kPanelHeight + 8);
      trajectory_panel(body, take, marker_count, marker, markers[marker], px, py, duration,
                       page.units);
    }
    const size_t rows = (group.markers.size() + kPanelColumns - 1) / kPanelColumns;
    y += static_cast<double>(rows) * (kPanelHeight + 8) + 8;
  }
}

// The document around the body: size, title, style sheet, background.
std::string svg_document(const std::string& title, double height, const std::string& body) {
  std::string svg;
  svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(kPageWidth, 0) +
         "\" height=\"" + num(std::ceil(height), 0) + "\" viewBox=\"0 0 " + num(kPageWidth, 0) +
         " " + num(std::ceil(height), 0) + "\">\n";
  svg += "<title>romface profile report: " + escape(title) + "</title>\n";
  svg +=
      "<style>\n"
      "text { font-family: 'DejaVu Sans', 'Helvetica Neue', Arial, sans-serif; fill: #222; }\n"
      ".title { font-size: 20px; font-weight: bold; }\n"
      ".heading { font-size: 16px; font-weight: bold; }\n"
      ".group { font-size: 13px; font-weight: bold; fill: #33475b; }\n"
      ".colhead { font-size: 12px; font-weight: bold; fill: #444; }\n"
      ".name { font-size: 12px; }\n"
      ".note { font-size: 12px; fill: #555; }\n"
      ".small { font-size: 11px; fill: #555; }\n"
      ".tiny { font-size: 9px; fill: #888; }\n"
      ".axis { font-size: 10px; font-weight: bold; fill: #666; }\n"
      ".tag { font-size: 9px; fill: #8a6d00; }\n"
      ".warn { font-size: 11px; font-weight: bold; fill: #b00020; }\n"
      ".rest { stroke: #111; stroke-width: 2; }\n"
      ".zero { stroke: #999; stroke-width: 0.6; stroke-dasharray: 2 2; }\n"
      ".trajectory { fill: none; stroke-width: 1; stroke-linejoin: round; }\n"
      ".tracex { stroke: #c0392b; stroke-width: 1.5; }\n"
      ".tracey { stroke: #218c3c; stroke-width: 1.5; }\n"
      ".tracez { stroke: #1f5fb4; stroke-width: 1.5; }\n"
      "path.trajectory { stroke-width: 1; }\n"
      "</style>\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  svg += body;
  svg += "</svg>\n";
  return svg;
}

}  // namespace

std::string marker_region(const std::string& name) {
  std::string lower;
  for (const char c : name) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (contains(lower, "brow") || contains(lower, "forehead")) return "Brows & forehead";
  if (contains(lower, "nose") || contains(lower, "nostril") || contains(lower, "nasal"))
    return "Nose";
  if (contains(lower, "eye") || contains(lower, "lid") || contains(lower, "orbit")) return "Eyes";
  if (contains(lower, "cheek") || contains(lower, "puff")) return "Cheeks";
  if (contains(lower, "lip") || contains(lower, "mouth") || contains(lower, "oris"))
    return "Mouth & lips";
  if (contains(lower, "chin") || contains(lower, "jaw")) return "Jaw & chin";
  if (contains(lower, "ear") || contains(lower, "bhd") || contains(lower, "head") ||
      contains(lower, "temple"))
    return "Head (rigid)";
  return "";
}

std::string render_svg_report(const ReportInput& input) {
  const std::vector<Group> groups = group_markers(input.markers);
  Page page;
  page.units = escape(input.units);
  title_block(page, input);
  range_section(page, input.markers, groups);
  if (input.take && !input.take->times.empty())
    trajectory_section(page, *input.take, input.markers, groups);
  page.y += kMargin;
  return svg_document(input.title, page.y, page.body.text);
}

}  // namespace romface::pipeline
