// `beeline tables` read back: the headers it wrote for the firmware
// (examples/firmware: fw_ref.hpp at the rig's size, fw_half.hpp at half
// scale), compiled in, must hold exactly the tables generated in memory from
// the same rig (remap/generate.hpp, geometry/rays_generate.hpp), and the
// sizes and constants must match.
//
//   beeline_tables_check RIG.yaml
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "beeline/geometry/rays_generate.hpp"
#include "beeline/io/calibration.hpp"
#include "beeline/remap/generate.hpp"
#include "fw_half.hpp"
#include "fw_ref.hpp"

namespace {

int errors = 0;

void expect(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "beeline_tables_check: %s\n", what.c_str());
    ++errors;
  }
}

template <typename T>
bool same(const T* a, const std::vector<T>& b) {
  return b.empty() || std::memcmp(a, b.data(), b.size() * sizeof(T)) == 0;
}

bool same_taps(const beeline::RemapTap* a, const std::vector<beeline::RemapTap>& b) {
  for (std::size_t i = 0; i < b.size(); ++i)
    if (a[i].x != b[i].x || a[i].y != b[i].y || a[i].fx != b[i].fx || a[i].fy != b[i].fy) return false;
  return true;
}

// One header (namespace NS) against the rig's tables at params p.
template <typename Flash, int W, int H>
void check(const char* name, const beeline::io::Rig& rig, const beeline::RemapParams& p, int disparities, int window,
           const Flash& flash, const beeline::RemapTableView front, const beeline::RemapTableView rear,
           const beeline::RayTable<W, H>& rays, std::size_t front_taps, std::size_t rear_taps) {
  (void)flash;
  const std::string n = name;
  expect(W == p.width && H == p.height, n + ": remapped size");
  expect(disparities > 0 && window >= 3, n + ": matcher constants");
  const beeline::io::RigRemapCameras cams = beeline::io::remap_cameras(rig);
  const beeline::RemapCamera* cam[2] = {&cams.front, &cams.rear};
  const beeline::RemapTableView* got[2] = {&front, &rear};
  const std::size_t taps[2] = {front_taps, rear_taps};
  for (int i = 0; i < 2; ++i) {
    const std::string which = n + (i == 0 ? " front" : " rear");
    std::size_t count = 0;
    expect(beeline::remap_table_tap_count(*cam[i], p, count) == beeline::Status::ok, which + ": tap count");
    std::vector<std::uint8_t> codes(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height));
    std::vector<std::uint32_t> starts(static_cast<std::size_t>(p.height) + 1);
    std::vector<beeline::RemapTap> t(count);
    beeline::RemapTableView v;
    expect(beeline::generate_remap_table(*cam[i], p, {codes.data(), codes.size(), starts.data(), starts.size(),
                                                      t.data(), t.size()}, v) == beeline::Status::ok,
           which + ": generation");
    expect(taps[i] == count && got[i]->num_taps() == count, which + ": number of taps");
    expect(got[i]->raw_width == v.raw_width && got[i]->raw_height == v.raw_height, which + ": raw size");
    expect(got[i]->width == v.width && got[i]->height == v.height, which + ": size");
    expect(same(got[i]->pixel_code, codes), which + ": pixel codes");
    expect(same(got[i]->row_start, starts), which + ": row starts");
    expect(same_taps(got[i]->taps, t), which + ": taps");
    expect(beeline::validate_remap_table(*got[i]) == beeline::Status::ok, which + ": validate_remap_table");
  }
  beeline::RayParams rp;
  rp.width = p.width;
  rp.height = p.height;
  rp.psi_min_deg = p.psi_min_deg;
  rp.psi_max_deg = p.psi_max_deg;
  rp.r_max = p.r_max;
  auto ref = std::make_unique<beeline::RayTable<W, H>>();
  expect(beeline::generate_ray_table(rp, *ref) == beeline::Status::ok, n + ": ray table generation");
  expect(rays.width == ref->width && rays.height == ref->height, n + ": ray table size");
  expect(std::memcmp(rays.r_q14, ref->r_q14, sizeof ref->r_q14) == 0, n + ": ray table rows");
  expect(std::memcmp(rays.sin_q14, ref->sin_q14, sizeof ref->sin_q14) == 0, n + ": ray table sines");
  expect(std::memcmp(rays.cos_q14, ref->cos_q14, sizeof ref->cos_q14) == 0, n + ": ray table cosines");
  expect(beeline::check_ray_table(rays) == beeline::Status::ok, n + ": check_ray_table");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: beeline_tables_check RIG.yaml\n");
    return 2;
  }
  const beeline::io::RigResult rr = beeline::io::read_rig(argv[1]);
  if (!rr.ok()) {
    std::fprintf(stderr, "beeline_tables_check: %s\n", rr.error.c_str());
    return 2;
  }
  const beeline::io::Rig& rig = rr.rig;
  expect(fw_ref::baseline_m == static_cast<float>(rig.baseline()), "baseline");
  expect(fw_ref::r_max == static_cast<float>(rig.remap.r_max), "r_max");
  expect(fw_ref::num_disparities == rig.match.num_disparities && fw_ref::window == rig.match.window,
         "matcher settings");
  check("fw_ref", rig, rig.remap, fw_ref::num_disparities, fw_ref::window, 0, fw_ref::front_table(),
        fw_ref::rear_table(), fw_ref::ray_table, fw_ref::front_num_taps, fw_ref::rear_num_taps);
  beeline::RemapParams half = rig.remap;
  half.width /= 2;
  half.height /= 2;
  expect(fw_half::num_disparities == (rig.match.num_disparities + 1) / 2, "half: disparities");
  check("fw_half", rig, half, fw_half::num_disparities, fw_half::window, 0, fw_half::front_table(),
        fw_half::rear_table(), fw_half::ray_table, fw_half::front_num_taps, fw_half::rear_num_taps);
  expect(fw_ref::table_bytes == fw_ref::front_table().bytes() + fw_ref::rear_table().bytes() +
                                    sizeof(beeline::RayTable<fw_ref::width, fw_ref::height>),
         "table_bytes");
  if (errors == 0)
    std::printf("beeline_tables_check: fw_ref.hpp (%zu bytes) and fw_half.hpp (%zu bytes) equal the tables of %s\n",
                fw_ref::table_bytes, fw_half::table_bytes, argv[1]);
  return errors == 0 ? 0 : 1;
}
