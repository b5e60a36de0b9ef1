// Writing a Job back: one TOML table with every value spelled out (JobTable), printed by toml++ as
// job.resolved.toml, so that ParseJob(JobToToml(job)) == job; and the job hash, taken of the same
// table's canonical form.
#include <toml++/toml.h>

#include "common/hash.h"
#include "common/toml_text.h"
#include "jobs/job.h"
#include "pipeline/direction_set.h"

namespace hogel {
namespace {

toml::array Vec(glm::dvec3 v) {
  return toml::array{v.x, v.y, v.z};
}

template <typename E>
std::string N(E value) {
  return std::string(Name(value));
}

toml::table ObjectTable(const ObjectSpec& o) {
  toml::table t{{"type", N(o.type)}, {"center_mm", Vec(o.center_mm)}};
  switch (o.type) {
    case ObjectType::kSphere:
      t.insert("radius_mm", o.radius_mm);
      break;
    case ObjectType::kBox:
      t.insert("size_mm", Vec(o.size_mm));
      break;
    case ObjectType::kRect:
      t.insert("size_mm", toml::array{o.size_mm.x, o.size_mm.y});
      break;
  }
  t.insert("color", Vec(o.color));
  t.insert("specular", o.specular);
  t.insert("shininess", o.shininess);
  t.insert("checker", int64_t(o.checker));
  return t;
}

toml::table SceneTable(const SceneSpec& s) {
  toml::table t;
  if (!s.mesh.empty()) t.insert("mesh", s.mesh);
  if (s.builtin) t.insert("builtin", N(*s.builtin));
  t.insert("placement", N(s.placement));
  if (s.placement == Placement::kTransform) {
    toml::array m;
    for (double v : s.transform) m.push_back(v);
    t.insert("transform", std::move(m));
  }
  if (s.placement == Placement::kFit) {
    t.insert("fit",
             toml::table{{"center_mm", Vec(s.fit_center_mm)}, {"radius_mm", s.fit_radius_mm}});
  }
  t.insert("specular", s.specular);
  t.insert("shininess", s.shininess);
  t.insert("background", Vec(s.background));
  t.insert("ambient", s.ambient);
  t.insert("strict_textures", s.strict_textures);
  // Written only when not the default, so that jobs without them keep their hash.
  if (s.simplify_target_error_mm) {
    t.insert("simplify", toml::table{{"target_error_mm", *s.simplify_target_error_mm}});
  } else if (s.simplify != SimplifyMode::kNone || s.simplify_stated) {
    t.insert("simplify", N(s.simplify));
  }
  if (s.simplify_detail != 1.0) t.insert("simplify_detail", s.simplify_detail);
  if (!s.objects.empty()) {
    toml::array objects;
    for (const ObjectSpec& o : s.objects) objects.push_back(ObjectTable(o));
    t.insert("objects", std::move(objects));
  }
  return t;
}

// What a table is for: the resolved job (everything), or its identity for the hash (without what
// cannot change a byte of the output: the output folder and the orthogonal-planes memory budget,
// which only decides how the same lattice is cut into tiles).
enum class JobTableUse { kResolved, kIdentity };

toml::table MethodTable(const MethodOptions& m, JobTableUse use) {
  if (m.planner.enabled) {
    return toml::table{{"name", "auto"}, {"within_floor_db", m.planner.within_floor_db}};
  }
  toml::table t{{"name", N(m.name)}, {"supersample", int64_t(m.supersample)}};
  auto insert_auto = [&](const char* key) {
    t.insert(key, "auto");
    t.insert("detail", m.detail);
    if (m.min_window_x > 0) {
      t.insert("min_window", toml::array{int64_t(m.min_window_x), int64_t(m.min_window_y)});
    }
  };
  if (m.name == MethodKind::kTwoPlane) {
    if (m.auto_resolution) {
      insert_auto("window");
    } else {
      t.insert("window", toml::array{int64_t(m.window_x), int64_t(m.window_y)});
    }
    t.insert("filter", N(m.filter));
  }
  if (m.name == MethodKind::kDpp) {
    if (m.adaptive.Enabled()) {
      t.insert("adaptive", toml::table{{"max_level", int64_t(m.adaptive.max_level)},
                                       {"min_level", int64_t(m.adaptive.CoarseLevel())},
                                       {"tolerance", m.adaptive.tolerance}});
    } else if (m.auto_resolution) {
      insert_auto("level");
    } else if (m.frequency > 0) {
      // The seed's level where the frequency is one (so such jobs keep the hash they had).
      const int level = DirectionSet::LevelOf(m.frequency);
      if (level >= 0)
        t.insert("level", int64_t(level));
      else
        t.insert("frequency", int64_t(m.frequency));
    } else {
      t.insert("match_2pp", toml::array{int64_t(m.match_2pp_x), int64_t(m.match_2pp_y)});
    }
    t.insert("selection", N(m.selection));
    if (m.selection == DppSelection::kCone && m.cone_half_angle_deg > 0) {
      t.insert("cone_half_angle_deg", m.cone_half_angle_deg);
    }
    t.insert("kernel", N(m.kernel));
    t.insert("keep_lightfield", m.keep_lightfield);
  }
  t.insert("planes", N(m.planes));
  if (m.planes == Planes::kOrthogonal) {
    t.insert("ortho_spacing", m.ortho_spacing);
    t.insert("ortho_reconstruction", N(m.ortho_reconstruction));
    if (use == JobTableUse::kResolved) t.insert("memory_budget_mb", m.memory_budget_mb);
  }
  return t;
}

toml::table JobTable(const Job& job, JobTableUse use) {
  toml::table t;
  t.insert("scene", SceneTable(job.scene));
  toml::array lights;
  for (const LightSpec& l : job.lights) {
    lights.push_back(toml::table{
        {"direction", Vec(l.direction)}, {"color", Vec(l.color)}, {"intensity", l.intensity}});
  }
  t.insert("lights", std::move(lights));
  t.insert("hologram",
           toml::table{{"hogels", toml::array{int64_t(job.hogels_x), int64_t(job.hogels_y)}}});
  t.insert("method", MethodTable(job.method, use));
  toml::table output{{"format", N(job.output.format)},
                     {"bit_depth", int64_t(job.output.bit_depth)},
                     {"compression", N(job.output.compression)}};
  if (use == JobTableUse::kResolved) output.insert("dir", job.output.dir);
  // Only when asked for: jobs without depth keep the canonical form (and hash) they had.
  if (job.output.depth) {
    output.insert("depth", true);
    output.insert("depth_format", N(job.output.depth_format));
  }
  // Only when turned off, for the same reason.
  if (!job.output.preview_pyramid) output.insert("preview_pyramid", false);
  t.insert("output", std::move(output));
  toml::table printer;
  AddPrinterToToml(job.printer, &printer);
  t.insert("printer", std::move(printer));
  return t;
}

}  // namespace

std::string JobToToml(const Job& job) {
  return std::string("# Resolved job written by hogel ") + HOGEL_VERSION +
         ": every default spelled out, paths absolute.\n\n" +
         FormatToml(JobTable(job, JobTableUse::kResolved));
}

std::string JobHash(const Job& job, const std::vector<TextureSource>& textures) {
  // The rule (README, "Job hash"): version tag, the canonical JSON of the resolved job without its
  // output folder and memory budget, then the XXH3 of the mesh file and of every external texture
  // file it uses, in the order given. Reformatting the job file, or a change in how TOML is
  // written, cannot change it; a different value, mesh or texture always does.
  std::string text =
      "hogel job hash 1\n" + CanonicalJson(JobTable(job, JobTableUse::kIdentity)) + "\n";
  if (!job.scene.mesh.empty()) text += "mesh " + HashHex(HashFile(job.scene.mesh)) + "\n";
  for (const TextureSource& t : textures) {
    text += t.found ? "texture " + HashHex(HashFile(t.path)) + "\n"
                    : "texture missing " + t.reference + "\n";
  }
  return HashHex(Hash64(text));
}

}  // namespace hogel
