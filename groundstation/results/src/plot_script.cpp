// Writing gnuplot scripts: the quoting and number formats of every script and data file, the
// terminal lines, the plots folder. The run figures and skein-sweep's figures share these.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "plot_internal.hpp"

namespace fs = std::filesystem;

namespace skein::plots {

// A gnuplot double-quoted string whose text reads literally in enhanced mode, except where the
// caller inserts enhanced markup itself (use raw() for that part).
std::string q(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\\\\\"; break;
      case '_': case '^': case '@': case '&': case '{': case '}': case '~':
        out += "\\\\";
        out += c;
        break;
      case '\n': out += "\\n"; break;
      default: out += c;
    }
  }
  return out + "\"";
}

// A single-quoted gnuplot string (file names): no escapes but '' for '.
std::string sq(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";
    else out += c;
  }
  return out + "'";
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

std::string g(double v) { return fmt("%.7g", v); }

void writeFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw PlotError("cannot write " + path.string());
  out << text;
  if (!out) throw PlotError("failed writing " + path.string());
}

std::string terminal(const PlotOptions& o, bool png, const std::string& base) {
  std::ostringstream os;
  if (png)
    os << "set terminal pngcairo size " << o.png_width << "," << o.png_height
       << " enhanced font 'DejaVu Sans,15' linewidth 1.3 background rgb 'white'\n"
       << "set output " << sq(base + ".png") << "\n";
  else
    os << "set terminal svg size " << o.png_width << "," << o.png_height
       << " enhanced font 'DejaVu Sans,15' linewidth 1.3 background rgb 'white'\n"
       << "set output " << sq(base + ".svg") << "\n";
  return os.str();
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += sep;
    out += parts[i];
  }
  return out;
}

std::string plotCommand(const std::vector<std::string>& clauses) {
  return "plot " + join(clauses, ", \\\n     ") + "\n";
}

void preparePlotsFolder(const fs::path& plots) {
  std::error_code ec;
  fs::remove_all(plots / "data", ec);  // no stale series from an earlier drawing
  for (const fs::path& p : {plots, plots / "data", plots / "gnuplot"}) {
    fs::create_directories(p, ec);
    if (ec) throw PlotError("cannot create " + p.string() + ": " + ec.message());
  }
}

void writeFigureScript(const fs::path& plots, const PlotOptions& o, const std::string& header,
                       const std::string& name, const std::string& body) {
  std::string script = header;
  for (bool png : {true, false})
    script += "\n" + terminal(o, png, name) + "reset\nset encoding utf8\n" + body + "set output\n";
  writeFile(plots / "gnuplot" / (name + ".gp"), script);
  std::error_code ec;
  for (const char* ext : {".png", ".svg"}) fs::remove(plots / (name + ext), ec);
}

}  // namespace skein::plots
