// beeline: the desktop command line around the library.
//
//   beeline match LEFT RIGHT -o OUT.pfm [options]   disparities of an image pair
//   beeline synth-pair DIR [options]                a textured pair with a known shift
//   beeline fit DISP.pfm [options]                  roll, pitch, height and clearance as JSON (cmd_fit.cpp)
//   beeline render --scene arena|terrain -o DIR     synthetic raw frames and truth (cmd_render.cpp)
//   beeline run FRONT REAR --rig RIG.yaml          the pipeline on one raw pair, JSON as fit (cmd_run.cpp)
//   beeline calibrate-stereo FRONT REAR --rig RIG.yaml -o RIG.yaml   rear camera correction (cmd_calibrate.cpp)
//   beeline tables RIG.yaml -o tables.hpp          remap and ray tables as a header for flash (cmd_tables.cpp)
//
// Every error prints one line on stderr and exits with status 2; outputs are
// written only once everything has succeeded, each one atomically, so a
// failed run never leaves a partial output file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include "beeline/core/fixed_point.hpp"
#include "beeline/core/image.hpp"
#include "beeline/core/status.hpp"
#include "beeline/filter/scharr.hpp"
#include "beeline/io/image_io.hpp"
#include "beeline/io/matching_frame.hpp"
#include "beeline/io/pfm.hpp"
#include "beeline/sim/texture.hpp"
#include "beeline/stereo/sad.hpp"
#include "cli_common.hpp"
#include "cmd_calibrate.hpp"
#include "cmd_demo.hpp"
#include "cmd_fly.hpp"
#include "cmd_fit.hpp"
#include "cmd_render.hpp"
#include "cmd_run.hpp"
#include "cmd_tables.hpp"

namespace {

using beeline_cli::exit_error;
using beeline_cli::fail;
using beeline_cli::Output;
using beeline_cli::write_outputs;


// The capacity of the CLI's matcher: the widest image it matches (after the
// transposition for --axis x, the image height) and the library's largest
// disparity range. About 34 MB of working memory, hence on the heap.
using Matcher = beeline::SadMatcher<4096, 64>;


std::string status_message(const std::string& what, beeline::Status s) { return what + ": " + beeline::to_string(s); }

using Grey = std::vector<std::uint8_t>;


bool parse_axis(const std::string& s, beeline::Axis& axis) {
  if (s == "y") return axis = beeline::Axis::y, true;
  if (s == "x") return axis = beeline::Axis::x, true;
  return false;
}

// ---------------------------------------------------------------- match

struct MatchOptions {
  std::string left, right, out, png, truth;
  std::string axis = "y";
  int disparities = 16;
  int window = 9;
  int window_cols = 0;
  double lr_tolerance = 1.0;  // px
  bool no_lr_check = false;
  int uniqueness = 0;
  int texture = 0;
  bool no_prefilter = false;
  int prefilter_shift = beeline::scharr_default_shift;
};

void add_match(CLI::App& app, MatchOptions& o) {
  CLI::App* m = app.add_subcommand("match", "Disparities of an image pair, as a PFM in the LEFT (front) frame");
  m->add_option("LEFT", o.left, "Front (axis y) or left (axis x) image: PNG, PGM or PPM")->required();
  m->add_option("RIGHT", o.right, "Rear (axis y) or right (axis x) image, same size")->required();
  m->add_option("-o,--output", o.out, "Output disparities (PFM, float px, NaN where invalid)")->required();
  m->add_option("--axis", o.axis,
                "y: coaxial, front row k matches rear row k + d (default); "
                "x: Middlebury, left column x matches right column x - d")
      ->capture_default_str();
  m->add_option("--disparities", o.disparities, "Disparity range: d in [0, N), 1..64")->capture_default_str();
  m->add_option("--window", o.window,
                "SAD window along the search (rows for axis y), odd, 3..31; square unless --window-cols")
      ->capture_default_str();
  m->add_option("--window-cols", o.window_cols,
                "SAD window across the search, odd, 3..15, at most 225 pixels in all; 0: square")
      ->capture_default_str();
  auto* tol = m->add_option("--lr-tolerance", o.lr_tolerance, "Bidirectional check tolerance, px")
                  ->capture_default_str();
  m->add_flag("--no-lr-check", o.no_lr_check, "Skip the bidirectional check")->excludes(tol);
  m->add_option("--uniqueness", o.uniqueness, "Uniqueness margin in percent, 0 (off) to 1000")->capture_default_str();
  m->add_option("--texture", o.texture, "Texture threshold (window sum of |I - 128|), 0 (off) to 65535")
      ->capture_default_str();
  m->add_flag("--no-prefilter", o.no_prefilter, "Match raw intensities, without the Scharr prefilter");
  m->add_option("--prefilter-shift", o.prefilter_shift, "Scharr 8-bit scale: g / 2^N + 128, saturated (default 4)")
      ->check(CLI::Range(0, 8));
  m->add_option("--png", o.png, "Also write a visualisation: grey by disparity, invalid black");
  m->add_option("--truth", o.truth, "Ground truth PFM (LEFT frame, NaN/inf unknown): report the error");
}

// The option checks that need no image; each message names the option.
int check_match_options(const MatchOptions& o, beeline::Axis& axis, beeline::MatchParams& p) {
  using beeline::Status;
  using beeline::to_string;
  if (!parse_axis(o.axis, axis)) return fail("--axis " + o.axis + ": must be x or y");
  p.window = o.window;
  p.window_cols = o.window_cols;
  if (!beeline::sad_window_rows_valid(p.window))
    return fail("--window " + std::to_string(o.window) + ": " + to_string(Status::bad_window));
  if (!beeline::sad_window_cols_valid(p.window_cols))
    return fail("--window-cols " + std::to_string(o.window_cols) + ": " + to_string(Status::bad_window) +
                " (or 0: square)");
  if (!beeline::sad_window_area_valid(p))
    return fail("--window " + std::to_string(p.rows()) + " x --window-cols " + std::to_string(p.cols()) + ": " +
                to_string(Status::bad_window));
  if (o.disparities < 1 || o.disparities > Matcher::max_disparities)
    return fail("--disparities " + std::to_string(o.disparities) + ": " + to_string(Status::bad_disparity_range) +
                " (1 to 64)");
  if (!(o.lr_tolerance >= 0.0) || o.lr_tolerance > 64.0)
    return fail("--lr-tolerance: " + std::string(to_string(Status::bad_parameter)) + " (0 to 64 px)");
  if (o.uniqueness < 0 || o.uniqueness > 1000)
    return fail("--uniqueness " + std::to_string(o.uniqueness) + ": " + to_string(Status::bad_parameter) +
                " (0 to 1000)");
  if (o.texture < 0 || o.texture > 65535)
    return fail("--texture " + std::to_string(o.texture) + ": " + to_string(Status::bad_parameter) +
                " (0 to 65535)");
  p.num_disparities = o.disparities;
  p.lr_check = !o.no_lr_check;
  p.lr_tolerance_q4 = static_cast<int>(std::lround(o.lr_tolerance * beeline::disparity_one));
  p.uniqueness_percent = o.uniqueness;
  p.texture_threshold = o.texture;
  return 0;
}

int run_match(const MatchOptions& o) {
  using beeline::Axis;
  using beeline::Status;
  Axis axis = Axis::y;
  beeline::MatchParams params;
  if (int rc = check_match_options(o, axis, params)) return rc;

  beeline::io::GreyImage left = beeline::io::load_grey(o.left);
  if (!left.ok()) return fail(left.error);
  beeline::io::GreyImage right = beeline::io::load_grey(o.right);
  if (!right.ok()) return fail(right.error);
  if (left.width != right.width || left.height != right.height) {
    return fail(status_message("LEFT " + std::to_string(left.width) + "x" + std::to_string(left.height) +
                                   ", RIGHT " + std::to_string(right.width) + "x" + std::to_string(right.height),
                               Status::size_mismatch));
  }
  const int w = left.width;
  const int h = left.height;
  const int extent = axis == Axis::y ? h : w;
  if (o.disparities >= extent) {
    return fail("--disparities " + std::to_string(o.disparities) + ": " +
                beeline::to_string(Status::bad_disparity_range) + " (image extent along " + o.axis + " is " +
                std::to_string(extent) + ")");
  }
  beeline::io::PfmImage truth;
  if (!o.truth.empty()) {
    truth = beeline::io::read_pfm(o.truth);
    if (!truth.ok()) return fail(truth.error);
    if (truth.width != w || truth.height != h) {
      return fail(status_message("--truth " + o.truth + " is " + std::to_string(truth.width) + "x" +
                                     std::to_string(truth.height) + ", images " + std::to_string(w) + "x" +
                                     std::to_string(h),
                                 Status::size_mismatch));
    }
  }

  // The matcher's frame (io/matching_frame.hpp, shared with the dataset
  // tests): prefilter in the images' own frame with the derivative along the
  // matching axis, then for axis x transpose and mirror, so that left column
  // x is row W - 1 - x and its match x - d is row k + d.
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  beeline::io::MatchingPair pair;
  if (Status s = beeline::io::prepare_pair(left.view(), right.view(), axis, o.no_prefilter ? -1 : o.prefilter_shift, pair); s != Status::ok)
    return fail(status_message("prefilter", s));
  const auto t1 = clock::now();

  auto matcher = std::make_unique<Matcher>();
  if (Status s = matcher->configure(params, pair.width, pair.height); s != Status::ok) {
    std::string what = "matcher";
    if (s == Status::too_large) {
      what += " (at most " + std::to_string(Matcher::max_width) + " px " + (axis == Axis::y ? "wide" : "high") + ")";
    }
    return fail(status_message(what, s));
  }
  std::vector<beeline::disparity_q4> disp(static_cast<std::size_t>(pair.width) * static_cast<std::size_t>(pair.height));
  const beeline::ImageView<beeline::disparity_q4> disp_view(disp.data(), pair.width, pair.height);
  const auto t2 = clock::now();
  const Status ms = matcher->match(pair.front_view(), pair.rear_view(), disp_view);
  const auto t3 = clock::now();
  if (ms != Status::ok) return fail(status_message("match", ms));

  // Back to the LEFT frame, in float px, NaN where invalid.
  const std::vector<float> out = beeline::io::to_image_frame(disp_view, axis, w, h);
  const auto valid = static_cast<std::size_t>(std::count_if(out.begin(), out.end(), [](float v) { return !std::isnan(v); }));

  std::vector<Output> outputs;
  outputs.push_back({o.out, beeline::io::encode_pfm({out.data(), w, h})});
  if (!o.png.empty()) {
    // Valid disparities span grey 1..255 over [0, N - 1]; 0 is kept for invalid.
    Grey vis(out.size());
    const float scale = 254.0f / static_cast<float>(std::max(1, o.disparities - 1));
    for (std::size_t i = 0; i < out.size(); ++i) {
      vis[i] = std::isnan(out[i]) ? std::uint8_t{0}
                                  : static_cast<std::uint8_t>(std::min(255L, 1L + std::lround(out[i] * scale)));
    }
    outputs.push_back({o.png, beeline::io::encode_png_grey({vis.data(), w, h})});
    if (outputs.back().bytes.empty()) return fail(o.png + ": cannot encode PNG");
  }

  std::string truth_summary;
  if (!o.truth.empty()) {
    double sum2 = 0.0, sum = 0.0;
    std::size_t n = 0, bad = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(out[i]) || !std::isfinite(truth.pixels[i])) continue;
      const double e = static_cast<double>(out[i]) - static_cast<double>(truth.pixels[i]);
      sum += e;
      sum2 += e * e;
      bad += std::fabs(e) > 1.0 ? 1u : 0u;
      ++n;
    }
    char buf[160];
    if (n == 0) {
      std::snprintf(buf, sizeof buf, "; truth: no pixel valid in both");
    } else {
      const double dn = static_cast<double>(n);
      std::snprintf(buf, sizeof buf, "; truth: rms %.3f px, mean %+.3f px, >1px %.2f %% of %zu px", std::sqrt(sum2 / dn),
                    sum / dn, 100.0 * static_cast<double>(bad) / dn, n);
    }
    truth_summary = buf;
  }

  if (int rc = write_outputs(outputs)) return rc;
  auto ms_of = [](clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::printf("beeline match: %dx%d axis %s, d 0..%d, window %dx%d: valid %.1f %%, match %.2f ms (prefilter and layout %.2f ms)%s\n",
              w, h, o.axis.c_str(), o.disparities - 1, o.window, o.window_cols ? o.window_cols : o.window,
              100.0 * static_cast<double>(valid) / static_cast<double>(out.size()), ms_of(t3 - t2), ms_of(t1 - t0),
              truth_summary.c_str());
  return 0;
}

// ---------------------------------------------------------------- synth-pair

struct SynthOptions {
  std::string dir;
  int width = 200;
  int height = 288;
  double shift = 3.3;
  std::uint64_t seed = 1;
  std::string axis = "y";
};

void add_synth(CLI::App& app, SynthOptions& o) {
  CLI::App* s = app.add_subcommand(
      "synth-pair",
      "Write a textured pair with a known sub-pixel shift and its truth: axis y: DIR/front.png, DIR/rear.png "
      "(rear(x, y) = front(x, y - S)); axis x: DIR/left.png, DIR/right.png (right(x, y) = left(x + S, y)); "
      "and DIR/truth.pfm");
  s->add_option("DIR", o.dir, "Output folder (created if missing)")->required();
  s->add_option("--width", o.width, "Width, px")->capture_default_str();
  s->add_option("--height", o.height, "Height, px")->capture_default_str();
  s->add_option("--shift", o.shift, "Disparity S, px, 0 <= S < extent along the axis")->capture_default_str();
  s->add_option("--seed", o.seed, "Texture seed, 0 to 2^64 - 1")->check(CLI::NonNegativeNumber)->capture_default_str();
  s->add_option("--axis", o.axis, "y: coaxial (front/rear), x: Middlebury (left/right)")->capture_default_str();
}

int run_synth(const SynthOptions& o) {
  beeline::Axis axis = beeline::Axis::y;
  if (!parse_axis(o.axis, axis)) return fail("--axis " + o.axis + ": must be x or y");
  constexpr int max_side = 16384;
  if (o.width < 1 || o.width > max_side) return fail("--width " + std::to_string(o.width) + ": must be 1 to 16384");
  if (o.height < 1 || o.height > max_side)
    return fail("--height " + std::to_string(o.height) + ": must be 1 to 16384");
  const int extent = axis == beeline::Axis::y ? o.height : o.width;
  if (!(o.shift >= 0.0) || o.shift >= static_cast<double>(extent))
    return fail("--shift: must be at least 0 and below the extent along the axis (" + std::to_string(extent) + ")");

  const bool ya = axis == beeline::Axis::y;
  const std::vector<std::uint8_t> first = beeline::sim::render_texture(o.seed, o.width, o.height, 0.0, 0.0);
  // Axis y: rear(x, y) = T(x, y - S) = front(x, y - S), front row k at rear row k + S.
  // Axis x: right(x, y) = T(x + S, y) = left(x + S, y), left column x at right column x - S.
  const std::vector<std::uint8_t> second =
      beeline::sim::render_texture(o.seed, o.width, o.height, ya ? 0.0 : -o.shift, ya ? o.shift : 0.0);

  // The truth is the correspondence itself, not what a matcher can reach:
  // NaN only where the matching point falls outside the second image, i.e.
  // rows k with k + S > H - 1 (axis y) or columns x with x - S < 0 (axis x).
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> truth(first.size());
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      const bool inside = ya ? static_cast<double>(y) + o.shift <= static_cast<double>(o.height - 1)
                             : static_cast<double>(x) - o.shift >= 0.0;
      truth[static_cast<std::size_t>(y) * static_cast<std::size_t>(o.width) + static_cast<std::size_t>(x)] =
          inside ? static_cast<float>(o.shift) : nan;
    }
  }

  std::error_code ec;
  std::filesystem::create_directories(o.dir, ec);
  if (ec) return fail(o.dir + ": cannot create the folder: " + ec.message());
  const std::string base = o.dir + "/";
  std::vector<Output> outputs;
  outputs.push_back({base + (ya ? "front.png" : "left.png"), beeline::io::encode_png_grey({first.data(), o.width, o.height})});
  outputs.push_back({base + (ya ? "rear.png" : "right.png"), beeline::io::encode_png_grey({second.data(), o.width, o.height})});
  for (const Output& out : outputs)
    if (out.bytes.empty()) return fail(out.path + ": cannot encode PNG");
  outputs.push_back({base + "truth.pfm", beeline::io::encode_pfm({truth.data(), o.width, o.height})});
  if (int rc = write_outputs(outputs)) return rc;
  std::printf("beeline synth-pair: %dx%d, shift %g px along %s, seed %llu -> %s\n", o.width, o.height, o.shift,
              o.axis.c_str(), static_cast<unsigned long long>(o.seed), o.dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"beeline: coaxial stereo from the command line"};
  app.require_subcommand(1);
  MatchOptions match;
  SynthOptions synth;
  add_match(app, match);
  add_synth(app, synth);
  beeline_cli::FitOptions fit;
  beeline_cli::add_fit(app, fit);
  beeline_cli::add_render(app);
  beeline_cli::add_demo(app);
  beeline_cli::add_fly(app);
  beeline_cli::RunOptions run;
  beeline_cli::TablesOptions tables;
#if BEELINE_HAVE_CALIBRATE
  beeline_cli::add_run(app, run);
  beeline_cli::add_calibrate(app);
  beeline_cli::add_tables(app, tables);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 would add a second line ("Run with --help ..."); keep errors to one.
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    return fail(what);
  }
  if (app.got_subcommand("match")) return run_match(match);
  if (app.got_subcommand("fit")) return beeline_cli::run_fit(fit);
  if (app.got_subcommand("render")) return beeline_cli::run_render();
  if (app.got_subcommand("demo")) return beeline_cli::run_demo();
  if (app.got_subcommand("fly")) return beeline_cli::run_fly();
#if BEELINE_HAVE_CALIBRATE
  if (app.got_subcommand("run")) return beeline_cli::run_run(run);
  if (app.got_subcommand("calibrate-stereo")) return beeline_cli::run_calibrate();
  if (app.got_subcommand("tables")) return beeline_cli::run_tables(tables);
#endif
  return run_synth(synth);
}
