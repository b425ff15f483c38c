// The pipeline object against the stages called one by one, and its checks.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "beeline/pipeline.hpp"
#include "beeline/remap/packed_table.hpp"
#include "beeline/remap/generate.hpp"
#include "beeline/sim/texture.hpp"

namespace {

using beeline::Status;
using Config = beeline::PipelineConfig<64, 96, 16>;
using Table = beeline::RemapTableStorage<64, 96, 64 * 96 * 16>;
constexpr int raw_w = 320, raw_h = 240;

beeline::RemapCamera small_camera() {
  beeline::RemapCamera cam;
  cam.model = beeline::KannalaBrandt<double>::from_opencv_fisheye(75, 75, 159.5, 119.5, 0.01, -0.002, 0, 0);
  cam.raw_width = raw_w;
  cam.raw_height = raw_h;
  cam.R_body_cam = beeline::mounting_upright();
  return cam;
}

beeline::RemapParams small_params() {
  beeline::RemapParams p;
  p.width = 64;
  p.height = 96;
  return p;
}

struct Fixture {
  std::unique_ptr<Table> front_table = std::make_unique<Table>();
  std::unique_ptr<Table> rear_table = std::make_unique<Table>();
  std::unique_ptr<beeline::Pipeline<Config>> pipeline = std::make_unique<beeline::Pipeline<Config>>();
  std::vector<std::uint8_t> front_raw = beeline::sim::render_texture(3, raw_w, raw_h, 0, 0);
  std::vector<std::uint8_t> rear_raw = beeline::sim::render_texture(3, raw_w, raw_h, 0.7, 1.9);
  Fixture() {
    beeline::RemapCamera rear = small_camera();
    rear.model.u0 += 1.5;  // a slightly different rear camera, so the tables differ
    EXPECT_EQ(beeline::generate_remap_table(small_camera(), small_params(), *front_table), Status::ok);
    EXPECT_EQ(beeline::generate_remap_table(rear, small_params(), *rear_table), Status::ok);
  }
};

TEST(Pipeline, EqualsTheStagesCalledOneByOne) {
  Fixture fx;
  beeline::MatchParams mp;
  mp.window = 7;
  ASSERT_EQ(fx.pipeline->configure(fx.front_table->view(), fx.rear_table->view(), mp), Status::ok);
  ASSERT_EQ(fx.pipeline->process({fx.front_raw.data(), raw_w, raw_h}, {fx.rear_raw.data(), raw_w, raw_h}), Status::ok);

  const std::size_t n = 64 * 96;
  std::vector<std::uint8_t> f(n), r(n), fg(n), rg(n);
  std::vector<beeline::disparity_q4> d(n);
  ASSERT_EQ(beeline::remap(fx.front_table->view(), {fx.front_raw.data(), raw_w, raw_h}, {f.data(), 64, 96}), Status::ok);
  ASSERT_EQ(beeline::remap(fx.rear_table->view(), {fx.rear_raw.data(), raw_w, raw_h}, {r.data(), 64, 96}), Status::ok);
  ASSERT_EQ(beeline::scharr_u8({f.data(), 64, 96}, {fg.data(), 64, 96}), Status::ok);
  ASSERT_EQ(beeline::scharr_u8({r.data(), 64, 96}, {rg.data(), 64, 96}), Status::ok);
  auto m = std::make_unique<beeline::SadMatcher<64, 16>>();
  ASSERT_EQ(m->configure(mp, 64, 96), Status::ok);
  ASSERT_EQ(m->match({fg.data(), 64, 96}, {rg.data(), 64, 96}, {d.data(), 64, 96}), Status::ok);

  int valid = 0;
  for (int k = 0; k < 96; ++k)
    for (int c = 0; c < 64; ++c) {
      const std::size_t i = static_cast<std::size_t>(k * 64 + c);
      ASSERT_EQ(fx.pipeline->remapped_front()(c, k), f[i]);
      ASSERT_EQ(fx.pipeline->remapped_rear()(c, k), r[i]);
      ASSERT_EQ(fx.pipeline->disparity()(c, k), d[i]) << c << "," << k;
      valid += d[i] >= 0;
    }
  EXPECT_GT(valid, 100);  // the comparison covered real matches
}

TEST(Pipeline, RejectsBadSetUpAndFrames) {
  Fixture fx;
  const beeline::ImageView<const std::uint8_t> f(fx.front_raw.data(), raw_w, raw_h), r(fx.rear_raw.data(), raw_w, raw_h);
  EXPECT_EQ(fx.pipeline->process(f, r), Status::not_configured);

  // A table for another remapped size.
  auto other = std::make_unique<beeline::RemapTableStorage<64, 96, 64 * 96 * 16>>();
  beeline::RemapParams p = small_params();
  p.height = 90;
  ASSERT_EQ(beeline::generate_remap_table(small_camera(), p, *other), Status::ok);
  EXPECT_EQ(fx.pipeline->configure(fx.front_table->view(), other->view(), {}), Status::table_mismatch);
  EXPECT_EQ(fx.pipeline->configure(other->view(), fx.rear_table->view(), {}), Status::table_mismatch);
  // A table with no arrays.
  beeline::RemapTableView empty = fx.front_table->view();
  empty.taps = nullptr;
  EXPECT_EQ(fx.pipeline->configure(empty, fx.rear_table->view(), {}), Status::null_buffer);
  // Bad matcher parameters and prefilter scale.
  beeline::MatchParams bad;
  bad.window = 6;
  EXPECT_EQ(fx.pipeline->configure(fx.front_table->view(), fx.rear_table->view(), bad), Status::bad_window);
  bad = {};
  bad.num_disparities = 17;  // above the configuration's maximum
  EXPECT_EQ(fx.pipeline->configure(fx.front_table->view(), fx.rear_table->view(), bad), Status::bad_disparity_range);
  EXPECT_EQ(fx.pipeline->configure(fx.front_table->view(), fx.rear_table->view(), {}, 9), Status::bad_parameter);
  EXPECT_EQ(fx.pipeline->process(f, r), Status::not_configured);  // a failed configure leaves it unusable

  ASSERT_EQ(fx.pipeline->configure(fx.front_table->view(), fx.rear_table->view(), {}), Status::ok);
  // Raw frames of another size than the tables', null and short strides.
  EXPECT_EQ(fx.pipeline->process({fx.front_raw.data(), raw_w - 1, raw_h}, r), Status::table_mismatch);
  EXPECT_EQ(fx.pipeline->process(f, {fx.rear_raw.data(), raw_w, raw_h - 2}), Status::table_mismatch);
  EXPECT_EQ(fx.pipeline->process({nullptr, raw_w, raw_h}, r), Status::null_buffer);
  EXPECT_EQ(fx.pipeline->process(f, {fx.rear_raw.data(), raw_w, raw_h, raw_w - 1}), Status::stride_too_small);
  EXPECT_EQ(fx.pipeline->process(f, r), Status::ok);
}

// Packed tables (remap/packed_table.hpp): the same remapped images and map
// as the tables they were packed from, and their refusals.
TEST(Pipeline, PackedTablesGiveTheSameFrame) {
  Fixture fx;
  using Packed = beeline::PackedRemapTableStorage<64, 96, 8 * 96 * 16>;
  auto front = std::make_unique<Packed>();
  auto rear = std::make_unique<Packed>();
  ASSERT_LE(beeline::remap_packed_vectors(fx.front_table->view()), Packed::max_groups * 16);
  ASSERT_EQ(beeline::pack_remap_table(fx.front_table->view(), raw_w, front->memory(), &front->table), Status::ok);
  ASSERT_EQ(beeline::pack_remap_table(fx.rear_table->view(), raw_w, rear->memory(), &rear->table), Status::ok);
  auto packed = std::make_unique<beeline::Pipeline<Config>>();
  beeline::MatchParams mp;
  mp.window = 7;
  ASSERT_EQ(fx.pipeline->configure(fx.front_table->view(), fx.rear_table->view(), mp), Status::ok);
  ASSERT_EQ(packed->configure(front->view(), rear->view(), mp), Status::ok);
  const beeline::ImageView<const std::uint8_t> f(fx.front_raw.data(), raw_w, raw_h), r(fx.rear_raw.data(), raw_w, raw_h);
  ASSERT_EQ(fx.pipeline->process(f, r), Status::ok);
  ASSERT_EQ(packed->process(f, r), Status::ok);
  int valid = 0;
  for (int k = 0; k < 96; ++k)
    for (int c = 0; c < 64; ++c) {
      ASSERT_EQ(packed->remapped_front()(c, k), fx.pipeline->remapped_front()(c, k)) << c << "," << k;
      ASSERT_EQ(packed->remapped_rear()(c, k), fx.pipeline->remapped_rear()(c, k)) << c << "," << k;
      ASSERT_EQ(packed->disparity()(c, k), fx.pipeline->disparity()(c, k)) << c << "," << k;
      valid += packed->disparity()(c, k) >= 0;
    }
  EXPECT_GT(valid, 100);

  // Raw frames of another stride than the tables were packed for.
  std::vector<std::uint8_t> wide(static_cast<std::size_t>(raw_w + 4) * raw_h);
  EXPECT_EQ(packed->process({wide.data(), raw_w, raw_h, raw_w + 4}, r), Status::table_mismatch);
  EXPECT_EQ(packed->process(f, {wide.data(), raw_w, raw_h, raw_w + 4}), Status::table_mismatch);
  // Packed tables for another size, or corrupt: refused at configure.
  beeline::PackedRemapTableView small = front->view();
  small.height = 90;
  EXPECT_EQ(packed->configure(small, rear->view(), mp), Status::table_mismatch);
  const std::uint32_t saved = front->offset[5];
  front->offset[5] = static_cast<std::uint32_t>(front->view().max_offset()) + 1;
  EXPECT_EQ(packed->configure(front->view(), rear->view(), mp), Status::table_corrupt);
  EXPECT_EQ(packed->process(f, r), Status::not_configured);
  front->offset[5] = saved;
  // Back to plain tables: the table path again.
  ASSERT_EQ(packed->configure(fx.front_table->view(), fx.rear_table->view(), mp), Status::ok);
  std::vector<std::uint8_t> narrow(static_cast<std::size_t>(raw_w + 4) * raw_h, 9);
  EXPECT_EQ(packed->process({narrow.data(), raw_w, raw_h, raw_w + 4}, r), Status::ok);  // any stride
}

}  // namespace
