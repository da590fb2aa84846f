#include "directional/envelope_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/constants.hpp"
#include "core/xml.hpp"

namespace lab {

namespace {

constexpr const char* kColor = "#1f77b4";  // the first colour of matplotlib's cycle, as plot_w2env.py
constexpr double kWidth = 1100, kHeight = 500;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}


struct Point {
  double x, y;
};

// A closed polyline (and circle markers when `markers`), non-finite points skipped.
std::string curve(const std::vector<Point>& pts, const std::string& style, bool markers) {
  std::string d;
  for (const Point& p : pts)
    if (std::isfinite(p.x) && std::isfinite(p.y)) d += (d.empty() ? "" : " ") + num(p.x) + "," + num(p.y);
  if (d.empty()) return "";
  std::string out = "<polygon points=\"" + d + "\" fill=\"none\" " + style + "/>\n";
  if (markers)
    for (const Point& p : pts)
      if (std::isfinite(p.x) && std::isfinite(p.y))
        out += "<circle cx=\"" + num(p.x) + "\" cy=\"" + num(p.y) + "\" r=\"3\" fill=\"" + kColor + "\"/>\n";
  return out;
}

std::string text(double x, double y, const std::string& s, const std::string& anchor = "middle", int size = 11) {
  return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" text-anchor=\"" + anchor + "\" font-size=\"" +
         std::to_string(size) + "\">" + s + "</text>\n";
}

// About `count` round tick values (1, 2, 5 x 10^k) covering [lo, hi].
std::vector<double> ticks(double lo, double hi, int count) {
  const double raw = (hi - lo) / count;
  if (!(raw > 0) || !std::isfinite(raw)) return {};
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-9 * step ? 0.0 : v);
  return t;
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// Left panel: radius 1 + W2n against the probe direction.
std::string polar_panel(const DirectionalAnalysis& a) {
  const double cx = 275, cy = 270, R = 185, rmax = 2.1;
  auto at = [&](double theta_deg, double r) {
    const double t = deg_to_rad(theta_deg), s = std::max(r, 0.0) / rmax * R;
    return Point{cx + s * std::cos(t), cy - s * std::sin(t)};
  };
  std::string out = "<g id=\"w2-normalized\">\n";
  out += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(R) + "\" fill=\"none\" stroke=\"#000\"/>\n";
  for (double r : {0.5, 1.0, 1.5, 2.0})
    out += "<circle cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(r / rmax * R) +
           "\" fill=\"none\" stroke=\"#b0b0b0\" stroke-width=\"0.8\"/>\n";
  for (int k = 0; k < 8; ++k) {
    const Point e = at(45.0 * k, rmax), l = at(45.0 * k, rmax * 1.09);
    out += "<line x1=\"" + num(cx) + "\" y1=\"" + num(cy) + "\" x2=\"" + num(e.x) + "\" y2=\"" + num(e.y) +
           "\" stroke=\"#b0b0b0\" stroke-width=\"0.8\"/>\n";
    out += text(l.x, l.y + 4, std::to_string(45 * k) + "\u00b0");
  }
  const char* radius_labels[] = {"-0.5", "0", "0.5", "1"};
  for (int k = 0; k < 4; ++k) {
    const Point p = at(22.5, 0.5 * (k + 1));
    out += text(p.x + 3, p.y - 3, radius_labels[k], "start", 10);
  }
  // W2 = 0: W2n = 0, radius 1.
  std::vector<Point> zero;
  for (int k = 0; k < 360; ++k) zero.push_back(at(k, 1.0));
  out += curve(zero, "stroke=\"#d62728\" stroke-width=\"1\" stroke-dasharray=\"4,3\"", false);
  std::vector<Point> env;
  for (size_t k = 0; k < a.envelope.theta_deg.size(); ++k)
    env.push_back(at(a.envelope.theta_deg[k], 1 + a.envelope.w2_normalized[k]));
  out += curve(env, std::string("stroke=\"") + kColor + "\" stroke-width=\"1.5\"", true);
  if (a.model) {
    std::vector<Point> model;
    for (size_t k = 0; k < a.model->theta_deg.size(); ++k)
      model.push_back(at(a.model->theta_deg[k], 1 + a.model->w2_normalized[k]));
    out += curve(model, std::string("stroke=\"") + kColor + "\" stroke-width=\"0.8\" stroke-opacity=\"0.7\"", false);
  }
  out += text(cx, 40, "normalized W2 (radius 1 + W2n)", "middle", 13);
  return out + "</g>\n";
}

// Right panel: the strain response envelope, equal scales on both axes.
std::string strain_panel(const DirectionalAnalysis& a) {
  const double x0 = 640, x1 = 1070, y0 = 60, y1 = 430;  // plot area
  std::vector<Rendulic> all = a.strain_rendulic;
  if (a.model) all.insert(all.end(), a.model->strain.begin(), a.model->strain.end());
  double lo_h = INFINITY, hi_h = -INFINITY, lo_v = INFINITY, hi_v = -INFINITY;
  for (const Rendulic& r : all) {
    if (!std::isfinite(r.h) || !std::isfinite(r.v)) continue;
    lo_h = std::min(lo_h, r.h), hi_h = std::max(hi_h, r.h);
    lo_v = std::min(lo_v, r.v), hi_v = std::max(hi_v, r.v);
  }
  if (!(lo_h <= hi_h)) lo_h = lo_v = -1e-3, hi_h = hi_v = 1e-3;
  double span = std::max(hi_h - lo_h, hi_v - lo_v);
  if (!(span > 0)) span = std::max({std::abs(lo_h), std::abs(lo_v), 1e-9});
  // Data limits with 5 % margins, widened along one axis for equal scales.
  const double scale = std::min((x1 - x0) / ((hi_h - lo_h) + 0.1 * span), (y1 - y0) / ((hi_v - lo_v) + 0.1 * span));
  const double mh = 0.5 * (lo_h + hi_h), mv = 0.5 * (lo_v + hi_v);
  const double h_lo = mh - 0.5 * (x1 - x0) / scale, h_hi = mh + 0.5 * (x1 - x0) / scale;
  const double v_lo = mv - 0.5 * (y1 - y0) / scale, v_hi = mv + 0.5 * (y1 - y0) / scale;
  auto at = [&](double h, double v) { return Point{x0 + (h - h_lo) * scale, y1 - (v - v_lo) * scale}; };

  std::string out = "<g id=\"strain-response\">\n";
  out += "<rect x=\"" + num(x0) + "\" y=\"" + num(y0) + "\" width=\"" + num(x1 - x0) + "\" height=\"" + num(y1 - y0) +
         "\" fill=\"none\" stroke=\"#000\"/>\n";
  if (h_lo < 0 && h_hi > 0) {
    const Point p = at(0, 0);
    out += "<line x1=\"" + num(p.x) + "\" y1=\"" + num(y0) + "\" x2=\"" + num(p.x) + "\" y2=\"" + num(y1) +
           "\" stroke=\"#b3b3b3\" stroke-width=\"0.5\"/>\n";
  }
  if (v_lo < 0 && v_hi > 0) {
    const Point p = at(0, 0);
    out += "<line x1=\"" + num(x0) + "\" y1=\"" + num(p.y) + "\" x2=\"" + num(x1) + "\" y2=\"" + num(p.y) +
           "\" stroke=\"#b3b3b3\" stroke-width=\"0.5\"/>\n";
  }
  for (double t : ticks(h_lo, h_hi, 5)) {
    const double x = at(t, 0).x;
    out += "<line x1=\"" + num(x) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x) + "\" y2=\"" + num(y1 + 4) +
           "\" stroke=\"#000\"/>\n" + text(x, y1 + 17, tick_label(t), "middle", 10);
  }
  for (double t : ticks(v_lo, v_hi, 5)) {
    const double y = at(0, t).y;
    out += "<line x1=\"" + num(x0 - 4) + "\" y1=\"" + num(y) + "\" x2=\"" + num(x0) + "\" y2=\"" + num(y) +
           "\" stroke=\"#000\"/>\n" + text(x0 - 7, y + 4, tick_label(t), "end", 10);
  }
  std::vector<Point> env;
  for (const Rendulic& r : a.strain_rendulic) env.push_back(at(r.h, r.v));
  out += curve(env, std::string("stroke=\"") + kColor + "\" stroke-width=\"1.5\"", true);
  if (a.model) {
    std::vector<Point> model;
    for (const Rendulic& r : a.model->strain) model.push_back(at(r.h, r.v));
    out += curve(model, std::string("stroke=\"") + kColor + "\" stroke-width=\"0.8\" stroke-opacity=\"0.7\"", false);
  }
  out += text(0.5 * (x0 + x1), y1 + 38, "\u221a2 d\u03b5<tspan baseline-shift=\"sub\" font-size=\"9\">xx</tspan>",
              "middle", 12);
  out += "<text x=\"" + num(x0 - 62) + "\" y=\"" + num(0.5 * (y0 + y1)) + "\" text-anchor=\"middle\" font-size=\"12\" "
         "transform=\"rotate(-90 " + num(x0 - 62) + " " + num(0.5 * (y0 + y1)) + ")\">d\u03b5<tspan "
         "baseline-shift=\"sub\" font-size=\"9\">zz</tspan></text>\n";
  out += text(0.5 * (x0 + x1), 40, "incremental strain response (contraction &gt; 0)", "middle", 13);
  return out + "</g>\n";
}

std::string legend(const std::string& label) {
  const double x = 30, y = 445;
  std::string out = "<g id=\"legend\">\n";
  out += "<rect x=\"" + num(x - 6) + "\" y=\"" + num(y - 14) + "\" width=\"" +
         num(std::max<double>(120, 40 + 6.5 * label.size())) + "\" height=\"42\" fill=\"#fff\" stroke=\"#ccc\"/>\n";
  out += "<line x1=\"" + num(x) + "\" y1=\"" + num(y - 4) + "\" x2=\"" + num(x + 24) + "\" y2=\"" + num(y - 4) +
         "\" stroke=\"#d62728\" stroke-dasharray=\"4,3\"/>\n" + text(x + 30, y, "W2 = 0", "start", 10);
  out += "<line x1=\"" + num(x) + "\" y1=\"" + num(y + 14) + "\" x2=\"" + num(x + 24) + "\" y2=\"" + num(y + 14) +
         "\" stroke=\"" + kColor + "\" stroke-width=\"1.5\"/>\n<circle cx=\"" + num(x + 12) + "\" cy=\"" +
         num(y + 14) + "\" r=\"3\" fill=\"" + kColor + "\"/>\n" + text(x + 30, y + 18, xml_escape(label), "start", 10);
  return out + "</g>\n";
}

}  // namespace

std::string envelope_svg(const DirectionalAnalysis& a, const std::string& label) {
  std::string out = "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(kWidth) + "\" height=\"" + num(kHeight) +
         "\" viewBox=\"0 0 " + num(kWidth) + " " + num(kHeight) + "\" font-family=\"DejaVu Sans, sans-serif\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  out += polar_panel(a) + strain_panel(a) + legend(label);
  return out + "</svg>\n";
}

}  // namespace lab
