// kpam2 report DIR: one self-contained report.html in DIR (no server, no network): the tables
// (Table I and II form, reasons, paired tests, per instance, keypoint errors), the gallery and the
// plots when DIR has them, and keyframes of successful and failed trials; for a sweep directory
// (kpam2 sweep: DIR/sweep.md) the sweep's table over its points and its plots instead; for a
// directory holding sweeps (results/studies, results/engines), its SUMMARY.md, then each sweep's
// table, its compare.md and its plots after the runs'. Images are
// referenced beside it (paths relative to DIR). A script counts the images that loaded into
// <body data-images-loaded>, so a headless browser can check the page.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "cli/commands.h"
#include "common/error.h"
#include "report/tables.h"

namespace kpam2::cli {
namespace {

namespace fs = std::filesystem;

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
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

std::vector<std::string> Cells(const std::string& row) {
  std::vector<std::string> cells;
  std::string cur;
  for (size_t i = 1; i + 1 < row.size(); ++i) {  // inside the outer pipes
    if (row[i] == '\\' && i + 2 < row.size() && row[i + 1] == '|') {
      cur += '|';
      ++i;
    } else if (row[i] == '|') {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += row[i];
    }
  }
  cells.push_back(cur);
  for (auto& c : cells) {
    const size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    c = a == std::string::npos ? "" : c.substr(a, b - a + 1);
  }
  return cells;
}

// The Markdown the tables are written in (headings, paragraphs, pipe tables) as HTML.
std::string MarkdownToHtml(const std::string& md) {
  std::istringstream in(md);
  std::string line, html;
  std::vector<std::string> table;
  const auto flush = [&]() {
    if (table.empty()) return;
    html += "<table>\n";
    for (size_t r = 0; r < table.size(); ++r) {
      if (r == 1) continue;  // the |---| separator
      const char* tag = r == 0 ? "th" : "td";
      html += "<tr>";
      for (const auto& c : Cells(table[r])) html += std::string("<") + tag + ">" + Escape(c) + "</" + tag + ">";
      html += "</tr>\n";
    }
    html += "</table>\n";
    table.clear();
  };
  while (std::getline(in, line)) {
    if (!line.empty() && line.front() == '|') {
      table.push_back(line);
      continue;
    }
    flush();
    if (line.rfind("## ", 0) == 0) {
      html += "<h2>" + Escape(line.substr(3)) + "</h2>\n";
    } else if (line.rfind("### ", 0) == 0) {
      html += "<h3>" + Escape(line.substr(4)) + "</h3>\n";
    } else if (line.rfind("# ", 0) == 0) {
      html += "<h2>" + Escape(line.substr(2)) + "</h2>\n";
    } else if (!line.empty()) {
      html += "<p>" + Escape(line) + "</p>\n";
    }
  }
  flush();
  return html;
}

// The run directories under `dir`: itself if it holds trials.jsonl, else its subdirectories that do.
std::vector<std::string> RunDirs(const std::string& dir) {
  if (fs::exists(fs::path(dir) / "trials.jsonl")) return {dir};
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory() && fs::exists(e.path() / "trials.jsonl")) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The sweep directories (kpam2 sweep: sweep.md) among the subdirectories of `dir`, sorted.
std::vector<fs::path> SubSweepDirs(const std::string& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory() && fs::exists(e.path() / "sweep.md")) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The points of a sweep directory (kpam2 sweep): DIR/points/<point>/ that hold trials.jsonl.
std::vector<std::string> SweepPointDirs(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "points", ec)) {
    if (e.is_directory() && fs::exists(e.path() / "trials.jsonl")) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InputError(dir, "", "a sweep directory (sweep.md) without points/*/trials.jsonl");
  return out;
}

std::string Figure(const std::string& src, const std::string& caption) {
  return "<figure><img src=\"" + Escape(src) + "\" alt=\"" + Escape(caption) + "\"><figcaption>" + Escape(caption) +
         "</figcaption></figure>\n";
}

}  // namespace

int RunReport(const std::string& dir) {
  // A sweep (DIR/sweep.md, kpam2 sweep): its points are the runs, and its table the section.
  const bool sweep = fs::exists(fs::path(dir) / "sweep.md");
  const std::vector<std::string> runs = sweep ? SweepPointDirs(dir) : RunDirs(dir);
  // A directory of studies (results/studies): its runs and, each in a section, its sweeps.
  const std::vector<fs::path> sweeps = sweep ? std::vector<fs::path>{} : SubSweepDirs(dir);
  if (runs.empty() && sweeps.empty())
    throw InputError(dir, "", "no trials.jsonl or sweep.md here or in a subdirectory (a kpam2 run or sweep directory)");
  const std::vector<experiment::TrialRecord> records = experiment::ReadTrials(runs);
  const fs::path root = fs::absolute(dir);
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>kpam2 report</title>\n<style>\n"
      "body{font-family:sans-serif;margin:2em auto;max-width:1200px;color:#222}\n"
      "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 8px;font-size:0.9em}\n"
      "th{background:#eef}figure{display:inline-block;margin:6px;vertical-align:top}"
      "figure img{max-width:380px;border:1px solid #ccc}figcaption{font-size:0.8em;max-width:380px}\n"
      ".wide img{max-width:1150px}\n</style></head>\n<body data-images-loaded=\"0\">\n<h1>kpam2 report</h1>\n";
  html += sweep ? "<p>Sweep points: " : "<p>Runs: ";
  for (const auto& r : runs) {
    const std::string rel = fs::relative(fs::absolute(r), root).string();
    html += sweep ? "<a href=\"" + Escape(rel) + "/table.md\"><code>" + Escape(rel) + "</code></a> "
                  : "<code>" + Escape(rel) + "</code> ";
  }
  html += "— " + std::to_string(records.size()) + " trials.</p>\n";
  if (sweep) {
    // The points' records are not pooled into one Table I: each point is its own experiment.
    html += "<section id=\"sweep\">\n" + MarkdownToHtml(ReadText(root / "sweep.md")) + "</section>\n";
  } else if (!runs.empty()) {
    html += MarkdownToHtml(experiment::FormatTableMarkdown(records));
  }

  // Plots and the gallery, when the directory has them.
  std::vector<std::pair<std::string, std::string>> wide;
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root / "plots", ec)) {
    if (e.path().extension() == ".png") found.push_back(fs::relative(e.path(), root).string());
  }
  if (fs::exists(root / "gallery" / "gallery.png")) found.push_back("gallery/gallery.png");
  for (const auto& e : fs::directory_iterator(root / "gallery", ec)) {  // one gallery per task
    if (e.is_directory() && fs::exists(e.path() / "gallery.png"))
      found.push_back(fs::relative(e.path() / "gallery.png", root).string());
  }
  std::sort(found.begin(), found.end());
  for (const auto& f : found) wide.emplace_back(f, f);
  if (!wide.empty()) {
    html += "<h2>Plots and gallery</h2>\n<div class=\"wide\">\n";
    for (const auto& [src, caption] : wide) html += Figure(src, caption);
    html += "</div>\n";
  }

  // A directory of sweeps with its own summary (results/studies, results/engines): the summary
  // first, then each sweep's table, its comparison with another run (compare.md: scripts/engines.sh)
  // and its plots.
  if (!sweep && !sweeps.empty() && fs::exists(root / "SUMMARY.md")) {
    html += "<section id=\"summary\">\n" + MarkdownToHtml(ReadText(root / "SUMMARY.md")) + "</section>\n";
  }
  for (const fs::path& s : sweeps) {
    const std::string rel = fs::relative(fs::absolute(s), root).string();
    html += "<section class=\"sweep\" id=\"sweep-" + Escape(rel) + "\">\n<h2>Sweep <code>" + Escape(rel) + "</code></h2>\n";
    html += MarkdownToHtml(ReadText(s / "sweep.md"));
    if (fs::exists(s / "compare.md")) html += MarkdownToHtml(ReadText(s / "compare.md"));
    std::vector<std::string> plots;
    for (const auto& e : fs::directory_iterator(s / "plots", ec)) {
      if (e.path().extension() == ".png") plots.push_back(fs::relative(e.path(), root).string());
    }
    std::sort(plots.begin(), plots.end());
    html += "<div class=\"wide\">\n";
    for (const auto& f : plots) html += Figure(f, f);
    html += "</div>\n</section>\n";
  }

  // Keyframes: the rendered trials, successes first, then failures.
  std::string ok, failed;
  int shown = 0;
  for (const auto& r : records) {
    if (sweep) break;  // the same trial ids at every point: the keyframes are in each point's report
    for (const auto& run : runs) {
      const fs::path stem = fs::path(run) / "renders" / (r.method + "_" + std::to_string(r.trial));
      if (!fs::exists(stem.string() + "_first.png")) continue;
      const std::string rel = fs::relative(fs::absolute(stem), root).string();
      const std::string what = r.task + " " + r.id + " (" + r.instance + "): " +
                               (r.success ? std::string("inserted") : experiment::ToString(r.failure));
      std::string figs;
      for (const char* which : {"_first", "_contact", "_last"}) {
        if (fs::exists(stem.string() + which + ".png")) figs += Figure(rel + which + ".png", what + ", " + (which + 1));
      }
      (r.success ? ok : failed) += figs;
      ++shown;
      break;
    }
  }
  if (shown > 0) {
    html += "<h2>Keyframes of successful trials</h2>\n" + (ok.empty() ? "<p>None rendered.</p>\n" : ok);
    html += "<h2>Keyframes of failed trials</h2>\n" + (failed.empty() ? "<p>None rendered.</p>\n" : failed);
  }
  html +=
      "<script>window.addEventListener('load',function(){var n=0;for(const i of document.images)"
      "if(i.complete&&i.naturalWidth>0)n++;document.body.dataset.imagesLoaded=n;});</script>\n</body></html>\n";
  const fs::path out = root / "report.html";
  const fs::path tmp = root / "report.html.tmp";
  {
    std::ofstream f(tmp);
    f << html;
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, out);
  std::printf("report: %s (%zu trials)\n", out.string().c_str(), records.size());
  return 0;
}

}  // namespace kpam2::cli
