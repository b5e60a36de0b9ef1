#include "reports/charts.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/process.h"
#include "common/text.h"
#include "formats/output_dir.h"

namespace hogel {
namespace {

// A gnuplot string literal: single quotes take every character as it is, a quote is doubled.
std::string Quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += '\'';
    out += c == '\n' ? ' ' : c;
  }
  return out + "'";
}

}  // namespace

void WriteCsv(const std::string& path, const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (const auto& row : rows) out += CsvRow(row);
  WriteFileAtomically(path, out);
}

std::string HtmlTable(const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream out;
  out << "<table>";
  for (size_t r = 0; r < rows.size(); ++r) {
    out << "<tr>";
    for (const std::string& cell : rows[r]) {
      out << (r == 0 ? "<th>" : "<td>") << HtmlEscape(cell) << (r == 0 ? "</th>" : "</td>");
    }
    out << "</tr>";
  }
  out << "</table>";
  return out.str();
}

std::string RenderChart(const std::string& dir, const Chart& c) {
  namespace fs = std::filesystem;
  auto has_bars = [](const Series& s) {
    return !s.low.empty() && s.low.size() == s.x.size() && s.high.size() == s.x.size();
  };
  std::vector<std::vector<std::string>> rows{{"series", c.x_label, c.y_label, "low", "high"}};
  for (const Series& s : c.series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      rows.push_back({s.title, Fmt(s.x[i], 6), Fmt(s.y[i], 6), has_bars(s) ? Fmt(s.low[i], 6) : "",
                      has_bars(s) ? Fmt(s.high[i], 6) : ""});
    }
  WriteCsv((fs::path(dir) / (c.name + ".csv")).string(), rows);
  const std::string svg = (fs::path(dir) / (c.name + ".svg")).string();
  // gnuplot writes its SVG into a private folder of ours (mode 0700, a name nobody can guess),
  // never into the report folder, where a link planted at the name would lead elsewhere; the SVG
  // is then written there atomically like every other output.
  std::string scratch = (fs::temp_directory_path() / "hogel-chart-XXXXXX").string();
  if (!::mkdtemp(scratch.data())) {
    throw RuntimeError("cannot create a temporary folder for gnuplot: " +
                       std::string(std::strerror(errno)));
  }
  const std::string drawn = scratch + "/chart.svg";
  std::ostringstream script;
  script << "set terminal svg size 760,460 dynamic font 'sans,12' background '#ffffff'\n"
         << "set output " << Quoted(drawn) << "\n"
         << "set title " << Quoted(c.title) << "\nset xlabel " << Quoted(c.x_label)
         << "\nset ylabel " << Quoted(c.y_label) << "\nset grid\nset key outside right top\n";
  if (c.log_x) script << "set logscale x\n";
  if (c.log_y) script << "set logscale y\n";
  script << "plot ";
  for (size_t i = 0; i < c.series.size(); ++i) {
    const Series& s = c.series[i];
    script << (i ? ", " : "") << "'-' using "
           << (has_bars(s) ? "1:2:3:4 with yerrorbars " : "1:2 with ") << s.style << " title "
           << Quoted(s.title);
  }
  script << "\n";
  for (const Series& s : c.series) {
    for (size_t i = 0; i < s.x.size(); ++i) {
      script << Fmt(s.x[i], 9) << " " << Fmt(s.y[i], 9);
      if (has_bars(s)) script << " " << Fmt(s.low[i], 9) << " " << Fmt(s.high[i], 9);
      script << "\n";
    }
    script << "e\n";
  }
  const std::string script_path = svg + ".gp";
  WriteFileAtomically(script_path, script.str());
  // No shell between us and gnuplot: the script's path is one argument, whatever it contains.
  const ProgramResult run = RunProgram({"gnuplot", script_path});
  std::ifstream in(drawn);
  std::ostringstream text;
  text << in.rdbuf();
  std::error_code ec;
  fs::remove_all(scratch, ec);
  if (!run.started) {
    throw RuntimeError(
        "cannot run gnuplot: it is not installed (scripts/deps.sh installs gnuplot-nox)");
  }
  if (run.exit_code != 0 || text.str().empty()) {
    throw RuntimeError("gnuplot failed on " + script_path + " (exit " +
                       std::to_string(run.exit_code) + "): " + run.output);
  }
  WriteFileAtomically(svg, text.str());
  return text.str();
}

void WriteReportPage(const std::string& path, const std::string& title,
                     const std::vector<std::pair<std::string, std::string>>& sections) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>"
       << HtmlEscape(title)
       << "</title>\n<style>body{font:14px sans-serif;margin:24px;max-width:1100px}"
          "table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 8px;"
          "text-align:right}th{background:#eee}h2{margin-top:28px}svg{max-width:100%;height:auto}"
          "</style></head><body>\n<h1 id=\"report-title\">"
       << HtmlEscape(title) << "</h1>\n";
  for (const auto& [heading, body] : sections) {
    html << "<h2>" << HtmlEscape(heading) << "</h2>\n" << body << "\n";
  }
  html << "</body></html>\n";
  WriteFileAtomically(path, html.str());
}

}  // namespace hogel
