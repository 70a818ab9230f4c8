// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// correlation_null [--trials N] [--key K] [--svg FILE] [--table FILE]
//
// The correlation of random watermarks with a designated one, as in Fig. 5 of Yin et al.:
// for watermark lengths 50, 100, ..., 450 the designated watermark is watermark_bits(K, m)
// and N random watermarks (default 10,000) come from the "monte-carlo" stream of K. Reports
// the mean and the largest of their correlations next to the exact thresholds of false-
// positive probability 1e-4 and 1e-6. Prints one JSON object; optionally writes a Markdown
// table and an SVG plot.

#include <cgal_wm/io.h>
#include <cgal_wm/random.h>
#include <cgal_wm/statistics.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Row {
  std::size_t bits;
  double mean, max, threshold_4, threshold_6;
};

std::string fixed(double x, int digits)
{
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

std::string markdown_table(const std::vector<Row>& rows, std::size_t trials, const std::string& key)
{
  std::ostringstream s;
  s << "Correlation of " << trials << " random watermarks with the designated watermark of key `" << key
    << "`, and the exact thresholds of false-positive probability 1e-4 and 1e-6.\n\n";
  s << "| bits | mean | max (Monte Carlo) | threshold 1e-4 | threshold 1e-6 |\n";
  s << "|-----:|-----:|------------------:|---------------:|---------------:|\n";
  for (const auto& r : rows)
    s << "| " << r.bits << " | " << fixed(r.mean, 4) << " | " << fixed(r.max, 4) << " | " << fixed(r.threshold_4, 4)
      << " | " << fixed(r.threshold_6, 4) << " |\n";
  return s.str();
}

// Escapes the characters that are special in SVG text and attributes.
std::string xml_escape(const std::string& in)
{
  std::string out;
  for (char c : in) {
    switch (c) {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    default: out += c;
    }
  }
  return out;
}

std::string svg_plot(const std::vector<Row>& rows, std::size_t trials, const std::string& key)
{
  const double width = 720, height = 480;
  const double left = 70, right = 30, top = 50, bottom = 60;
  const double pw = width - left - right, ph = height - top - bottom;

  // x spans the lengths with half a step of margin; y starts at a multiple of 0.1 at or
  // below the lowest value (the mean may dip under 0) and ends at one above the highest.
  const double x0 = double(rows.front().bits) - 25, x1 = double(rows.back().bits) + 25;
  double lo = 0., hi = 0.;
  for (const auto& r : rows) {
    lo = std::min({lo, r.mean, r.max, r.threshold_6});
    hi = std::max({hi, r.mean, r.max, r.threshold_6});
  }
  const double y0 = std::floor(lo * 10. - 1e-9) / 10., y1 = std::ceil(hi * 10. + 1e-9) / 10.;
  auto X = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return top + (y1 - y) / (y1 - y0) * ph; };

  std::ostringstream s;
  s << std::fixed << std::setprecision(2);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << ' ' << height << "\" font-family=\"sans-serif\" font-size=\"13\">\n";
  s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << "<text x=\"" << width / 2 << "\" y=\"28\" text-anchor=\"middle\" font-size=\"15\">Correlation of "
    << trials << " random watermarks with the key's watermark (key \"" << xml_escape(key) << "\")</text>\n";

  // Grid, ticks and tick labels.
  for (double y = y0; y <= y1 + 1e-9; y += 0.1) {
    const double py = Y(y);
    s << "<line x1=\"" << left << "\" y1=\"" << py << "\" x2=\"" << left + pw << "\" y2=\"" << py
      << "\" stroke=\"#e0e0e0\"/>\n";
    s << "<line x1=\"" << left - 5 << "\" y1=\"" << py << "\" x2=\"" << left << "\" y2=\"" << py
      << "\" stroke=\"black\"/>\n";
    s << "<text x=\"" << left - 8 << "\" y=\"" << py + 4 << "\" text-anchor=\"end\">"
      << fixed(std::abs(y) < 1e-9 ? 0. : y, 1) << "</text>\n";
  }
  for (const auto& r : rows) {
    const double px = X(double(r.bits));
    s << "<line x1=\"" << px << "\" y1=\"" << top + ph << "\" x2=\"" << px << "\" y2=\"" << top + ph + 5
      << "\" stroke=\"black\"/>\n";
    s << "<text x=\"" << px << "\" y=\"" << top + ph + 20 << "\" text-anchor=\"middle\">" << r.bits << "</text>\n";
  }
  // Axes and their labels.
  s << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  if (y0 < 0.)
    s << "<line x1=\"" << left << "\" y1=\"" << Y(0.) << "\" x2=\"" << left + pw << "\" y2=\"" << Y(0.)
      << "\" stroke=\"#909090\"/>\n";
  s << "<text x=\"" << left + pw / 2 << "\" y=\"" << height - 18
    << "\" text-anchor=\"middle\">watermark length (bits)</text>\n";
  s << "<text transform=\"translate(20 " << top + ph / 2
    << ") rotate(-90)\" text-anchor=\"middle\">correlation</text>\n";

  struct Series {
    const char* label;
    const char* colour;
    const char* dash;
    double Row::*field;
  };
  const Series series[] = {{"exact threshold, false positives 1e-6", "#d62728", "", &Row::threshold_6},
                           {"max of random watermarks", "#1f77b4", "", &Row::max},
                           {"mean of random watermarks", "#2ca02c", "6 4", &Row::mean}};
  for (const auto& ser : series) {
    s << "<polyline fill=\"none\" stroke=\"" << ser.colour << "\" stroke-width=\"2\"";
    if (*ser.dash) s << " stroke-dasharray=\"" << ser.dash << '"';
    s << " points=\"";
    for (const auto& r : rows) s << X(double(r.bits)) << ',' << Y(r.*ser.field) << ' ';
    s << "\"/>\n";
    for (const auto& r : rows)
      s << "<circle cx=\"" << X(double(r.bits)) << "\" cy=\"" << Y(r.*ser.field) << "\" r=\"3\" fill=\""
        << ser.colour << "\"/>\n";
  }

  // Legend in the top right corner, where every curve has come down.
  const double lx = left + pw - 320, ly = top + 12;
  s << "<rect x=\"" << lx << "\" y=\"" << ly << "\" width=\"310\" height=\"" << 22 * 3 + 8
    << "\" fill=\"white\" stroke=\"#a0a0a0\"/>\n";
  for (std::size_t i = 0; i < 3; ++i) {
    const double y = ly + 18 + 22 * double(i);
    s << "<line x1=\"" << lx + 10 << "\" y1=\"" << y - 4 << "\" x2=\"" << lx + 40 << "\" y2=\"" << y - 4
      << "\" stroke=\"" << series[i].colour << "\" stroke-width=\"2\"";
    if (*series[i].dash) s << " stroke-dasharray=\"" << series[i].dash << '"';
    s << "/>\n";
    s << "<text x=\"" << lx + 48 << "\" y=\"" << y << "\">" << series[i].label << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

const char* const usage = "usage: correlation_null [--trials N] [--key K] [--svg FILE] [--table FILE]\n";

} // namespace

int main(int argc, char** argv)
{
  std::size_t trials = 10000;
  std::string key = "cgal_wm", svg, table;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const bool has_value = i + 1 < argc;
      if (a == "--trials" && has_value) {
        const std::string v = argv[++i];
        std::size_t used = 0;
        trials = std::stoul(v, &used);
        if (used != v.size() || v[0] == '-') throw std::invalid_argument(v);
      } else if (a == "--key" && has_value) key = argv[++i];
      else if (a == "--svg" && has_value) svg = argv[++i];
      else if (a == "--table" && has_value) table = argv[++i];
      else if (a == "--help" || a == "-h") {
        std::cout << usage;
        return 0;
      } else {
        std::cerr << usage;
        return 2;
      }
    }
  } catch (const std::exception&) {
    std::cerr << "correlation_null: --trials needs a non-negative integer\n" << usage;
    return 2;
  }

  std::vector<Row> rows;
  // One generator for the whole run, so the random watermarks of different lengths are
  // independent of one another.
  cgal_wm::Keyed_generator gen(key, "monte-carlo");
  for (std::size_t m = 50; m <= 450; m += 50) {
    const auto designated = cgal_wm::watermark_bits(key, m);
    const auto mc = cgal_wm::monte_carlo_null(designated, trials, gen);
    const auto positives = std::size_t(std::count(designated.begin(), designated.end(), 1));
    const cgal_wm::Correlation_null_distribution exact(m, positives);
    rows.push_back({m, mc.mean, mc.max, exact.threshold(1e-4), exact.threshold(1e-6)});
  }

  nlohmann::ordered_json out;
  out["trials"] = trials;
  out["key"] = key;
  out["lengths"] = nlohmann::ordered_json::array();
  for (const auto& r : rows)
    out["lengths"].push_back({{"bits", r.bits},
                              {"mean", r.mean},
                              {"max", r.max},
                              {"threshold_1e-4", r.threshold_4},
                              {"threshold_1e-6", r.threshold_6}});
  std::cout << out.dump() << std::endl;

  try {
    std::vector<cgal_wm::Output_file> outputs;
    if (!table.empty()) outputs.push_back({table, [&](std::ostream& os) { os << markdown_table(rows, trials, key); }});
    if (!svg.empty()) outputs.push_back({svg, [&](std::ostream& os) { os << svg_plot(rows, trials, key); }});
    cgal_wm::write_files_atomically(outputs);
  } catch (const std::exception& e) {
    std::cerr << "correlation_null: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
