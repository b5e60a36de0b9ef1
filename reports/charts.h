// Report pages: self-contained HTML with charts drawn by gnuplot (SVG, inlined) and the CSV/JSON
// data behind each chart written next to the page.
#pragma once

#include <string>
#include <vector>

#include "common/text.h"  // Fmt

namespace hogel {

struct Series {
  std::string title;
  std::vector<double> x, y;
  std::string style = "linespoints";  // gnuplot "with" style
  // Optional error bars: when set (one per point), drawn from low to high with the points;
  // `style` is then what follows "with yerrorbars" (e.g. "pt 7 ps 1.3").
  std::vector<double> low, high;
};

struct Chart {
  std::string name;  // file stem: NAME.csv, NAME.svg
  std::string title;
  std::string x_label, y_label;
  bool log_x = false, log_y = false;
  std::vector<Series> series;
};

// Writes NAME.csv (one row per point: series,x,y,low,high; low/high empty without error bars) and
// renders NAME.svg with gnuplot; returns the SVG text. Throws RuntimeError if gnuplot is missing or
// fails.
std::string RenderChart(const std::string& dir, const Chart& chart);

// A table as HTML rows (first row = header) and as CSV (NAME.csv).
std::string HtmlTable(const std::vector<std::vector<std::string>>& rows);
void WriteCsv(const std::string& path, const std::vector<std::vector<std::string>>& rows);

// The page: a title, then sections of (heading, html) in order.
void WriteReportPage(const std::string& path, const std::string& title,
                     const std::vector<std::pair<std::string, std::string>>& sections);

}  // namespace hogel
