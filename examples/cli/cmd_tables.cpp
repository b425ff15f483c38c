// `beeline tables`: see cmd_tables.hpp. The header it writes:
//
//   namespace NAME {
//   constexpr int raw_width, raw_height;          // the cameras' frames
//   constexpr int width, height;                  // the remapped image
//   constexpr int num_disparities, window;        // the matcher
//   constexpr float baseline_m, r_max, psi_min_deg, psi_max_deg;
//   constexpr std::size_t front_num_taps, rear_num_taps, table_bytes;
//   inline constexpr std::uint8_t   front_pixel_code[width * height];
//   inline constexpr std::uint32_t  front_row_start[height + 1];
//   inline constexpr beeline::RemapTap front_taps[front_num_taps];
//   (the same for rear_)
//   inline constexpr beeline::RayTable<width, height> ray_table;
//   constexpr beeline::RemapTableView front_table(), rear_table();
//   }
//
// Every array is constexpr, so a firmware build places it in read-only
// memory (flash) and the kernels read it there.
#include "cmd_tables.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "beeline/core/status.hpp"
#include "cli_common.hpp"

namespace beeline_cli {
namespace {

bool valid_identifier(const std::string& s) {
  if (s.empty()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (!(alpha || (digit && i > 0))) return false;
  }
  return true;
}

// Shortest decimal text that reads back as the same float, with an f suffix.
std::string float_literal(double v) {
  const float f = static_cast<float>(v);
  char buf[48];
  for (int prec = 6; prec <= 9; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, static_cast<double>(f));
    if (std::strtof(buf, nullptr) == f) break;
  }
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

template <typename T, typename Fmt>
void write_array(std::string& out, const char* type, const std::string& name, const std::vector<T>& v, int per_line,
                 Fmt fmt) {
  out += "inline constexpr " + std::string(type) + " " + name + "[" + std::to_string(v.empty() ? 1 : v.size()) +
         "] = {";
  if (v.empty()) out += "{}";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i % static_cast<std::size_t>(per_line) == 0) out += "\n   ";
    out += " " + fmt(v[i]) + ",";
  }
  out += "\n};\n";
}

}  // namespace

std::string make_table_set(const beeline::io::Rig& rig, bool scale_half, int max_taps_per_axis, TableSet& out) {
  using beeline::Status;
  out = TableSet{};
  out.remap = rig.remap;
  out.match = rig.match;
  if (max_taps_per_axis != 0) out.remap.max_taps_per_axis = max_taps_per_axis;
  if (scale_half) {
    out.remap.width = rig.remap.width / 2;
    out.remap.height = rig.remap.height / 2;
    out.match.num_disparities = (rig.match.num_disparities + 1) / 2;
    const int w = rig.match.window / 2;
    out.match.window = w < 3 ? 3 : (w % 2 == 0 ? w + 1 : w);
    if (out.remap.width < 1 || out.remap.height < 1) return "--scale half: the rig's remap size is too small";
  }
  const beeline::io::RigRemapCameras cams = beeline::io::remap_cameras(rig);
  const beeline::RemapCamera* cam[2] = {&cams.front, &cams.rear};
  const char* which[2] = {"front", "rear"};
  for (int i = 0; i < 2; ++i) {
    std::size_t n = 0;
    if (Status s = beeline::remap_table_tap_count(*cam[i], out.remap, n); s != Status::ok)
      return std::string(which[i]) + " remap table: " + beeline::to_string(s);
    out.codes[i].assign(static_cast<std::size_t>(out.remap.width) * static_cast<std::size_t>(out.remap.height), 0);
    out.starts[i].assign(static_cast<std::size_t>(out.remap.height) + 1, 0);
    out.taps[i].assign(n, beeline::RemapTap{});
    beeline::RemapTableView view;
    if (Status s = beeline::generate_remap_table(*cam[i], out.remap,
                                                 {out.codes[i].data(), out.codes[i].size(), out.starts[i].data(),
                                                  out.starts[i].size(), out.taps[i].data(), out.taps[i].size()},
                                                 view);
        s != Status::ok)
      return std::string(which[i]) + " remap table: " + beeline::to_string(s);
  }
  out.raw_width = cams.front.raw_width;
  out.raw_height = cams.front.raw_height;
  if (cams.rear.raw_width != out.raw_width || cams.rear.raw_height != out.raw_height)
    return "cam0 and cam1 resolutions differ: the firmware's frame buffers are of one size";
  out.rays.width = out.remap.width;
  out.rays.height = out.remap.height;
  out.rays.psi_min_deg = out.remap.psi_min_deg;
  out.rays.psi_max_deg = out.remap.psi_max_deg;
  out.rays.r_max = out.remap.r_max;
  // The fit's ray table at the remapped size (its capacity must hold it: the
  // proven bounds stop at 4096 a side).
  if (out.rays.width > 4096 || out.rays.height > 4096) return "ray table: above 4096 px a side";
  auto rays = std::make_unique<beeline::RayTable<4096, 4096>>();
  if (Status s = beeline::generate_ray_table(out.rays, *rays); s != Status::ok)
    return std::string("ray table: ") + beeline::to_string(s);
  out.r_q14.assign(rays->r_q14, rays->r_q14 + out.rays.height);
  out.sin_q14.assign(rays->sin_q14, rays->sin_q14 + out.rays.width);
  out.cos_q14.assign(rays->cos_q14, rays->cos_q14 + out.rays.width);
  out.baseline_m = rig.baseline();
  return {};
}

void add_tables(CLI::App& app, TablesOptions& o) {
  CLI::App* t = app.add_subcommand(
      "tables",
      "Generate the remap tables of both cameras and the fit's ray table offline, as a C++17 header of constexpr "
      "arrays (pixel codes, row starts, taps; the ray table) and their sizes, for firmware to place in flash");
  t->add_option("RIG", o.rig, "Rig file (a Kalibr camchain plus a beeline section)")->required();
  t->add_option("-o,--output", o.out, "Output header")->required();
  t->add_option("--name", o.name, "Namespace of the header's arrays and constants (a C++ identifier)")
      ->capture_default_str();
  t->add_option("--scale", o.scale,
                "full: the rig's remap size; half: half its cols, rows and disparities, window about half")
      ->capture_default_str();
  t->add_option("--max-taps-per-axis", o.max_taps_per_axis,
                "Anti-aliasing taps per axis, 1, 2, 4 or 8 (default 4): fewer taps, smaller tables");
}

int run_tables(const TablesOptions& o) {
  if (!valid_identifier(o.name)) return fail("--name " + o.name + ": must be a C++ identifier");
  if (o.scale != "full" && o.scale != "half") return fail("--scale " + o.scale + ": must be full or half");
  if (o.max_taps_per_axis != 0 && o.max_taps_per_axis != 1 && o.max_taps_per_axis != 2 && o.max_taps_per_axis != 4 &&
      o.max_taps_per_axis != 8)
    return fail("--max-taps-per-axis " + std::to_string(o.max_taps_per_axis) + ": must be 1, 2, 4 or 8");
  const beeline::io::RigResult rr = beeline::io::read_rig(o.rig);
  if (!rr.ok()) return fail(rr.error);
  TableSet t;
  if (std::string e = make_table_set(rr.rig, o.scale == "half", o.max_taps_per_axis, t); !e.empty())
    return fail(o.rig + ": " + e);

  const auto u = [](auto v) { return std::to_string(static_cast<long long>(v)); };
  const auto tap = [](const beeline::RemapTap& p) {
    return "{" + std::to_string(p.x) + "," + std::to_string(p.y) + "," + std::to_string(p.fx) + "," +
           std::to_string(p.fy) + "}";
  };
  std::string h;
  h += "// Remap tables (front and rear camera) and the plane fit's ray table of the rig\n";
  h += "// " + o.rig + (o.scale == "half" ? " at half scale" : "") + ", written by `beeline tables`. Do not edit:\n";
  h += "// regenerate. Format: beeline/remap/table.hpp and beeline/geometry/rays.hpp.\n";
  h += "#pragma once\n\n#include <cstddef>\n#include <cstdint>\n\n";
  h += "#include \"beeline/geometry/rays.hpp\"\n#include \"beeline/remap/table.hpp\"\n\n";
  h += "namespace " + o.name + " {\n\n";
  h += "constexpr int raw_width = " + u(t.raw_width) + ";\n";
  h += "constexpr int raw_height = " + u(t.raw_height) + ";\n";
  h += "constexpr int width = " + u(t.remap.width) + ";\n";
  h += "constexpr int height = " + u(t.remap.height) + ";\n";
  h += "constexpr int num_disparities = " + u(t.match.num_disparities) + ";\n";
  h += "constexpr int window = " + u(t.match.window) + ";\n";
  h += "constexpr int max_taps_per_axis = " + u(t.remap.max_taps_per_axis) + ";\n";
  h += "constexpr float baseline_m = " + float_literal(t.baseline_m) + ";\n";
  h += "constexpr float r_max = " + float_literal(t.remap.r_max) + ";\n";
  h += "constexpr float psi_min_deg = " + float_literal(t.remap.psi_min_deg) + ";\n";
  h += "constexpr float psi_max_deg = " + float_literal(t.remap.psi_max_deg) + ";\n";
  h += "constexpr std::size_t front_num_taps = " + u(t.taps[0].size()) + ";\n";
  h += "constexpr std::size_t rear_num_taps = " + u(t.taps[1].size()) + ";\n";
  h += "// Both remap tables (beeline::remap_table_bytes) and the ray table.\n";
  h += "constexpr std::size_t table_bytes = beeline::remap_table_bytes(width, height, front_num_taps) +\n"
       "                                    beeline::remap_table_bytes(width, height, rear_num_taps) +\n"
       "                                    sizeof(beeline::RayTable<width, height>);\n\n";
  const char* which[2] = {"front", "rear"};
  for (int i = 0; i < 2; ++i) {
    const std::string p = which[i];
    write_array(h, "std::uint8_t", p + "_pixel_code", t.codes[i], 32, u);
    write_array(h, "std::uint32_t", p + "_row_start", t.starts[i], 16, u);
    write_array(h, "beeline::RemapTap", p + "_taps", t.taps[i], 8, tap);
    h += "\n";
  }
  h += "inline constexpr beeline::RayTable<width, height> ray_table = {\n    width,\n    height,\n";
  const auto list = [&](const auto& v) {
    std::string s = "    {";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i % 16 == 0 ? "\n     " : "") + (" " + u(v[i]) + ",");
    return s + "\n    },\n";
  };
  h += list(t.r_q14) + list(t.sin_q14) + list(t.cos_q14) + "};\n\n";
  for (int i = 0; i < 2; ++i) {
    const std::string p = which[i];
    h += "constexpr beeline::RemapTableView " + p + "_table() noexcept {\n  return {raw_width, raw_height, width, height, " +
         p + "_pixel_code, " + p + "_row_start, " + p + "_taps};\n}\n";
  }
  h += "\n}  // namespace " + o.name + "\n";

  std::vector<Output> outputs;
  outputs.push_back({o.out, std::vector<std::uint8_t>(h.begin(), h.end())});
  if (int rc = write_outputs(outputs)) return rc;
  const std::size_t bytes = beeline::remap_table_bytes(t.remap.width, t.remap.height, t.taps[0].size()) +
                            beeline::remap_table_bytes(t.remap.width, t.remap.height, t.taps[1].size()) +
                            static_cast<std::size_t>(4 * t.rays.height + 4 * t.rays.width + 8);
  std::printf("beeline tables: %dx%d from %dx%d, %zu + %zu taps, %zu bytes of tables -> %s\n", t.remap.width,
              t.remap.height, t.raw_width, t.raw_height, t.taps[0].size(), t.taps[1].size(), bytes, o.out.c_str());
  return 0;
}

}  // namespace beeline_cli
