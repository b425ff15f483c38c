// A remap table generated into vectors, sized exactly, and a remap into a new
// image: what the end-to-end tests need to run raw frames through the library.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "beeline/remap/generate.hpp"
#include "beeline/remap/remap.hpp"

namespace beeline_test {

struct Table {
  std::vector<std::uint8_t> code;
  std::vector<std::uint32_t> rows;
  std::vector<beeline::RemapTap> taps;
  beeline::RemapTableView view;
};

inline Table make_table(const beeline::RemapCamera& cam, const beeline::RemapParams& p) {
  Table t;
  std::size_t n = 0;
  EXPECT_EQ(beeline::remap_table_tap_count(cam, p, n), beeline::Status::ok);
  t.code.resize(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height));
  t.rows.resize(static_cast<std::size_t>(p.height) + 1);
  t.taps.resize(n);
  const beeline::RemapTableBuffer buf{t.code.data(), t.code.size(), t.rows.data(),
                                      t.rows.size(), t.taps.data(), t.taps.size()};
  EXPECT_EQ(beeline::generate_remap_table(cam, p, buf, t.view), beeline::Status::ok);
  return t;
}

inline std::vector<std::uint8_t> remap_frame(const Table& t, const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(t.view.width) * static_cast<std::size_t>(t.view.height));
  EXPECT_EQ(beeline::remap(t.view, {raw.data(), t.view.raw_width, t.view.raw_height},
                           {out.data(), t.view.width, t.view.height}),
            beeline::Status::ok);
  return out;
}

}  // namespace beeline_test
