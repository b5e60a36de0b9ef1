// Writing a Job back as TOML: every value spelled out, numbers with round-trip precision, so that
// ParseJob(JobToToml(job)) == job.
#include <cstdio>
#include <sstream>

#include "common/hash.h"
#include "jobs/job.h"

namespace hogel {
namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string Str(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string Vec(glm::dvec3 v) { return "[" + Num(v.x) + ", " + Num(v.y) + ", " + Num(v.z) + "]"; }

void WriteObject(std::ostringstream& out, const ObjectSpec& o) {
  out << "\n[[scene.objects]]\ntype = " << Str(o.type) << "\ncenter_mm = " << Vec(o.center_mm)
      << "\n";
  if (o.type == "sphere") out << "radius_mm = " << Num(o.radius_mm) << "\n";
  if (o.type == "box") out << "size_mm = " << Vec(o.size_mm) << "\n";
  if (o.type == "rect") out << "size_mm = [" << Num(o.size_mm.x) << ", " << Num(o.size_mm.y) << "]\n";
  out << "color = " << Vec(o.color) << "\nspecular = " << Num(o.specular)
      << "\nshininess = " << Num(o.shininess) << "\nchecker = " << o.checker << "\n";
}

}  // namespace

std::string JobToToml(const Job& job) {
  std::ostringstream out;
  const SceneSpec& s = job.scene;
  out << "# Resolved job written by hogel " << HOGEL_VERSION
      << ": every default spelled out, paths absolute.\n\n[scene]\n";
  if (!s.mesh.empty()) out << "mesh = " << Str(s.mesh) << "\n";
  if (!s.builtin.empty()) out << "builtin = " << Str(s.builtin) << "\n";
  out << "placement = " << Str(s.placement) << "\n";
  if (s.placement == "transform") {
    out << "transform = [";
    for (int i = 0; i < 16; ++i) out << (i ? ", " : "") << Num(s.transform[i]);
    out << "]\n";
  }
  out << "specular = " << Num(s.specular) << "\nshininess = " << Num(s.shininess)
      << "\nbackground = " << Vec(s.background) << "\nambient = " << Num(s.ambient) << "\n";
  if (s.placement == "fit") {
    out << "fit = { center_mm = " << Vec(s.fit_center_mm)
        << ", radius_mm = " << Num(s.fit_radius_mm) << " }\n";
  }
  for (const ObjectSpec& o : s.objects) WriteObject(out, o);
  for (const LightSpec& l : job.lights) {
    out << "\n[[lights]]\ndirection = " << Vec(l.direction) << "\ncolor = " << Vec(l.color)
        << "\nintensity = " << Num(l.intensity) << "\n";
  }
  const MethodOptions& m = job.method;
  out << "\n[hologram]\nhogels = [" << job.hogels_x << ", " << job.hogels_y << "]\n"
      << "\n[method]\nname = " << Str(m.name) << "\nsupersample = " << m.supersample << "\n";
  if (m.name == "2pp") {
    out << "window = [" << m.window_x << ", " << m.window_y << "]\nfilter = " << Str(m.filter)
        << "\n";
  }
  if (m.name == "dpp") {
    if (m.level >= 0) {
      out << "level = " << m.level << "\n";
    } else {
      out << "match_2pp = [" << m.match_2pp_x << ", " << m.match_2pp_y << "]\n";
    }
    out << "selection = " << Str(m.selection) << "\n";
    if (m.selection == "cone" && m.cone_half_angle_deg > 0) {
      out << "cone_half_angle_deg = " << Num(m.cone_half_angle_deg) << "\n";
    }
    out << "kernel = " << Str(m.kernel) << "\nkeep_lightfield = "
        << (m.keep_lightfield ? "true" : "false") << "\n";
  }
  out << "planes = " << Str(m.planes) << "\n";
  if (m.planes == "orthogonal") {
    out << "ortho_spacing = " << Num(m.ortho_spacing) << "\northo_reconstruction = "
        << Str(m.ortho_reconstruction) << "\nmemory_budget_mb = " << m.memory_budget_mb << "\n";
  }
  out << "\n[output]\ndir = " << Str(job.output.dir) << "\nformat = " << Str(job.output.format)
      << "\nbit_depth = " << job.output.bit_depth
      << "\ncompression = " << Str(job.output.compression) << "\n";
  // The printer inline, last: its keys are top-level keys of the [printer] table.
  std::istringstream printer(PrinterToToml(job.printer));
  out << "\n[printer]\n" << printer.str();
  return out.str();
}

std::string JobHash(const Job& job) {
  Job anonymous = job;
  anonymous.output.dir.clear();
  std::string text = JobToToml(anonymous);
  if (!job.scene.mesh.empty()) text += HashHex(HashFile(job.scene.mesh));
  return HashHex(Hash64(text));
}

}  // namespace hogel
