// ports/pwm against a fake /sys/class/pwm tree in a scratch folder. The
// "kernel" of the fake is the write observer: a write to pwmchipN/export
// creates pwmchipN/pwmM/ with its files, as the real driver does.
#include "beeline/ports/sysfs_pwm.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using beeline::ports::PwmStatus;
using beeline::ports::ServoConfig;
using beeline::ports::ServoOutput;
using us = std::chrono::microseconds;

class FakePwmTree : public beeline_test::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    root_ = (dir_ / "pwm").string();
  }

  std::string chip(int n) const { return root_ + "/pwmchip" + std::to_string(n); }
  std::string chan(int n, int m) const { return chip(n) + "/pwm" + std::to_string(m); }

  static void put(const std::string& p, const std::string& text) {
    std::FILE* f = std::fopen(p.c_str(), "wb");
    ASSERT_NE(f, nullptr) << p;
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  static std::string get(const std::string& p) {
    std::string s;
    std::FILE* f = std::fopen(p.c_str(), "rb");
    if (!f) return "<missing>";
    char b[256];
    std::size_t n;
    while ((n = std::fread(b, 1, sizeof b, f)) > 0) s.append(b, n);
    std::fclose(f);
    while (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
  }

  void make_chip(int n, int npwm) {
    fs::create_directories(chip(n));
    put(chip(n) + "/npwm", std::to_string(npwm) + "\n");
    put(chip(n) + "/export", "");
    put(chip(n) + "/unexport", "");
  }
  void make_channel(int n, int m) {
    fs::create_directories(chan(n, m));
    for (const char* f : {"period", "duty_cycle", "enable"}) put(chan(n, m) + "/" + f, "0\n");
    put(chan(n, m) + "/polarity", "normal\n");
  }

  // Logs every write (relative to the root) and plays the kernel's part on export.
  beeline::ports::PwmWriteObserver observer(bool kernel_exports = true) {
    return [this, kernel_exports](const std::string& path, const std::string& value) {
      log_.push_back(path.substr(root_.size() + 1) + "=" + value);
      if (kernel_exports && path.size() > 7 && path.compare(path.size() - 7, 7, "/export") == 0) {
        const std::string chip_dir = path.substr(0, path.size() - 7);
        const int n = std::stoi(chip_dir.substr(chip_dir.rfind("pwmchip") + 7));
        make_channel(n, std::stoi(value));
      }
    };
  }

  std::string root_;
  std::vector<std::string> log_;
};

TEST_F(FakePwmTree, ExportsThenWritesPeriodBeforeDutyCycleAndEnablesOnFirstCommand) {
  make_chip(0, 2);
  ServoOutput s;
  ServoConfig c;
  c.channel = 1;
  ASSERT_EQ(s.open(c, root_, observer()), PwmStatus::ok) << s.last_error();
  EXPECT_EQ(get(chip(0) + "/export"), "1");
  EXPECT_EQ(get(chan(0, 1) + "/period"), "20000000");
  EXPECT_EQ(get(chan(0, 1) + "/duty_cycle"), "1500000");
  EXPECT_EQ(get(chan(0, 1) + "/enable"), "0");  // not yet armed
  EXPECT_EQ(s.state(), ServoOutput::State::neutral);
  ASSERT_EQ(s.command(0.5, us(0)), PwmStatus::ok) << s.last_error();
  EXPECT_EQ(get(chan(0, 1) + "/duty_cycle"), "1750000");
  EXPECT_EQ(get(chan(0, 1) + "/enable"), "1");
  const std::vector<std::string> want{"pwmchip0/export=1", "pwmchip0/pwm1/period=20000000",
                                      "pwmchip0/pwm1/duty_cycle=1500000", "pwmchip0/pwm1/duty_cycle=1750000",
                                      "pwmchip0/pwm1/enable=1"};
  EXPECT_EQ(log_, want);
}

TEST_F(FakePwmTree, AlreadyExportedChannelIsNotExportedAgainAndHighOldDutyIsLoweredFirst) {
  make_chip(0, 1);
  make_channel(0, 0);
  put(chan(0, 0) + "/period", "40000000\n");
  put(chan(0, 0) + "/duty_cycle", "30000000\n");  // above the new 20 ms period: the kernel would refuse the period
  ServoOutput s;
  ASSERT_EQ(s.open(ServoConfig{}, root_, observer()), PwmStatus::ok) << s.last_error();
  const std::vector<std::string> want{"pwmchip0/pwm0/duty_cycle=0", "pwmchip0/pwm0/period=20000000",
                                      "pwmchip0/pwm0/duty_cycle=1500000"};
  EXPECT_EQ(log_, want);
}

TEST_F(FakePwmTree, InversedPolarityIsSetToNormalWhileDisabled) {
  make_chip(0, 1);
  make_channel(0, 0);
  put(chan(0, 0) + "/polarity", "inversed\n");
  ServoOutput s;
  ASSERT_EQ(s.open(ServoConfig{}, root_, observer()), PwmStatus::ok) << s.last_error();
  EXPECT_EQ(get(chan(0, 0) + "/polarity"), "normal");
  ASSERT_GE(log_.size(), 2u);
  EXPECT_EQ(log_[log_.size() - 2], "pwmchip0/pwm0/enable=0");
  EXPECT_EQ(log_.back(), "pwmchip0/pwm0/polarity=normal");
}

TEST_F(FakePwmTree, PulseLimitsAndAsymmetricNeutral) {
  make_chip(0, 1);
  ServoOutput s;
  ServoConfig c;
  ASSERT_EQ(s.open(c, root_, observer()), PwmStatus::ok) << s.last_error();
  const std::pair<double, const char*> cases[] = {{-1.0, "1000000"}, {1.0, "2000000"}, {5.0, "2000000"},
                                                  {-7.0, "1000000"}, {0.0, "1500000"}, {-0.25, "1375000"},
                                                  {1e-9, "1500000"}};
  for (const auto& [cmd, want] : cases) {
    ASSERT_EQ(s.command(cmd, us(0)), PwmStatus::ok);
    EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), want) << "command " << cmd;
  }
  // Neutral at 1400 us: full travel both ways, each side scaled to its own span.
  ServoConfig a;
  a.neutral_us = 1400;
  EXPECT_DOUBLE_EQ(beeline::ports::servo_pulse_us(a, -0.5), 1200.0);
  EXPECT_DOUBLE_EQ(beeline::ports::servo_pulse_us(a, 0.5), 1700.0);
  EXPECT_DOUBLE_EQ(beeline::ports::servo_pulse_us(a, -1.0), 1000.0);
  EXPECT_DOUBLE_EQ(beeline::ports::servo_pulse_us(a, 1.0), 2000.0);
}

TEST_F(FakePwmTree, TrimShiftsEveryPulseAndReversalNegates) {
  make_chip(0, 2);
  ServoConfig c;
  c.trim_us = 40;
  ServoOutput s;
  ASSERT_EQ(s.open(c, root_, observer()), PwmStatus::ok) << s.last_error();
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "1540000");  // trimmed neutral
  ASSERT_EQ(s.command(0.5, us(0)), PwmStatus::ok);
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "1790000");
  ASSERT_EQ(s.command(1.0, us(0)), PwmStatus::ok);
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "2000000");  // clamped at max_us
  ServoConfig r;
  r.channel = 1;
  r.reversed = true;
  r.min_us = 1100;
  r.max_us = 1900;
  ServoOutput rs;
  ASSERT_EQ(rs.open(r, root_, observer()), PwmStatus::ok) << rs.last_error();
  ASSERT_EQ(rs.command(1.0, us(0)), PwmStatus::ok);
  EXPECT_EQ(get(chan(0, 1) + "/duty_cycle"), "1100000");
  ASSERT_EQ(rs.command(-0.5, us(0)), PwmStatus::ok);
  EXPECT_EQ(get(chan(0, 1) + "/duty_cycle"), "1700000");
}

TEST_F(FakePwmTree, WritesOnlyWhenThePulseChanges) {
  make_chip(0, 1);
  ServoOutput s;
  ASSERT_EQ(s.open(ServoConfig{}, root_, observer()), PwmStatus::ok);
  ASSERT_EQ(s.command(0.2, us(0)), PwmStatus::ok);
  const std::size_t writes = log_.size();
  put(chan(0, 0) + "/duty_cycle", "");  // a rewrite would show here
  put(chan(0, 0) + "/enable", "");
  for (int i = 1; i <= 5; ++i) ASSERT_EQ(s.command(0.2, us(i * 20000)), PwmStatus::ok);
  ASSERT_EQ(s.command(0.2000001, us(120000)), PwmStatus::ok);  // same pulse once rounded to the ns
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "");
  EXPECT_EQ(get(chan(0, 0) + "/enable"), "");
  EXPECT_EQ(log_.size(), writes);
  ASSERT_EQ(s.command(0.3, us(140000)), PwmStatus::ok);
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "1650000");
  EXPECT_EQ(get(chan(0, 0) + "/enable"), "");  // still enabled: not rewritten
  EXPECT_EQ(log_.size(), writes + 1);
}

TEST_F(FakePwmTree, WatchdogFailsafeNeutralThenDisableAndRearmOnFreshCommand) {
  make_chip(0, 1);
  ServoConfig c;
  c.watchdog_us = 200000;
  ServoOutput s;
  ASSERT_EQ(s.open(c, root_, observer()), PwmStatus::ok);
  EXPECT_EQ(s.tick(us(10000000)), PwmStatus::ok);  // nothing commanded yet: nothing to do
  EXPECT_EQ(s.state(), ServoOutput::State::neutral);
  ASSERT_EQ(s.command(-0.8, us(1000000)), PwmStatus::ok);
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "1100000");
  EXPECT_EQ(s.tick(us(1200000)), PwmStatus::ok);  // exactly at the timeout: still fresh
  EXPECT_EQ(s.state(), ServoOutput::State::active);
  log_.clear();
  EXPECT_EQ(s.tick(us(1200001)), PwmStatus::ok);
  EXPECT_EQ(s.state(), ServoOutput::State::failsafe);
  EXPECT_EQ(s.watchdog_trips(), 1);
  const std::vector<std::string> want{"pwmchip0/pwm0/duty_cycle=1500000", "pwmchip0/pwm0/enable=0"};
  EXPECT_EQ(log_, want);
  EXPECT_EQ(get(chan(0, 0) + "/enable"), "0");
  EXPECT_EQ(s.tick(us(5000000)), PwmStatus::ok);  // once
  EXPECT_EQ(log_.size(), 2u);
  ASSERT_EQ(s.command(0.4, us(5000000)), PwmStatus::ok);
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "1700000");
  EXPECT_EQ(get(chan(0, 0) + "/enable"), "1");
  EXPECT_EQ(s.state(), ServoOutput::State::active);
}

TEST_F(FakePwmTree, StopGoesNeutralDisablesAndUnexports) {
  make_chip(0, 1);
  ServoOutput s;
  ASSERT_EQ(s.open(ServoConfig{}, root_, observer()), PwmStatus::ok);
  ASSERT_EQ(s.command(1.0, us(0)), PwmStatus::ok);
  log_.clear();
  ASSERT_EQ(s.stop(), PwmStatus::ok) << s.last_error();
  const std::vector<std::string> want{"pwmchip0/pwm0/duty_cycle=1500000", "pwmchip0/pwm0/enable=0",
                                      "pwmchip0/unexport=0"};
  EXPECT_EQ(log_, want);
  EXPECT_EQ(s.state(), ServoOutput::State::stopped);
  EXPECT_EQ(s.command(0.0, us(1)), PwmStatus::not_open);
  EXPECT_EQ(s.stop(), PwmStatus::ok);  // twice is harmless
  EXPECT_EQ(log_.size(), 3u);
}

TEST_F(FakePwmTree, NanCommandGivesNeutralAndBadCommand) {
  make_chip(0, 1);
  ServoOutput s;
  ASSERT_EQ(s.open(ServoConfig{}, root_, observer()), PwmStatus::ok);
  ASSERT_EQ(s.command(1.0, us(0)), PwmStatus::ok);
  EXPECT_EQ(s.command(std::nan(""), us(1)), PwmStatus::bad_command);
  EXPECT_EQ(get(chan(0, 0) + "/duty_cycle"), "1500000");
  EXPECT_NE(s.last_error().find("NaN"), std::string::npos);
}

TEST_F(FakePwmTree, MissingChipIsAClearError) {
  fs::create_directories(root_);
  ServoOutput s;
  ServoConfig c;
  c.chip = 3;
  EXPECT_EQ(s.open(c, root_, observer()), PwmStatus::chip_missing);
  EXPECT_NE(s.last_error().find(chip(3) + " not found"), std::string::npos) << s.last_error();
  EXPECT_NE(s.last_error().find("dtoverlay"), std::string::npos) << s.last_error();
  EXPECT_EQ(s.command(0.0, us(0)), PwmStatus::not_open);
  EXPECT_TRUE(log_.empty());
}

TEST_F(FakePwmTree, MissingChannelIsAClearError) {
  make_chip(0, 2);
  ServoOutput s;
  ServoConfig c;
  c.channel = 2;
  EXPECT_EQ(s.open(c, root_, observer()), PwmStatus::channel_missing);
  EXPECT_NE(s.last_error().find("PWM channel 2 not found"), std::string::npos) << s.last_error();
  EXPECT_NE(s.last_error().find("has 2 channel(s)"), std::string::npos) << s.last_error();
  // Within npwm, but the channel never appears after export.
  ServoOutput t;
  c.channel = 1;
  EXPECT_EQ(t.open(c, root_, observer(false), std::chrono::milliseconds(20)), PwmStatus::channel_missing);
  EXPECT_NE(t.last_error().find("did not appear"), std::string::npos) << t.last_error();
}

TEST_F(FakePwmTree, PermissionDeniedIsReported) {
  if (::geteuid() == 0)
    GTEST_SKIP() << "running as root: file permissions do not apply to root, so a read-only file cannot be made "
                    "(WriteFailureIsReported covers failing writes for root)";
  make_chip(0, 1);
  make_channel(0, 0);
  ASSERT_EQ(::chmod((chan(0, 0) + "/period").c_str(), 0444), 0);
  ServoOutput s;
  EXPECT_EQ(s.open(ServoConfig{}, root_, observer()), PwmStatus::permission_denied);
  EXPECT_NE(s.last_error().find(chan(0, 0) + "/period"), std::string::npos) << s.last_error();
  EXPECT_NE(s.last_error().find("Permission denied"), std::string::npos) << s.last_error();
  EXPECT_NE(s.last_error().find("udev"), std::string::npos) << s.last_error();
}

TEST_F(FakePwmTree, WriteFailureIsReported) {
  make_chip(0, 1);
  make_channel(0, 0);
  ServoOutput s;
  ASSERT_EQ(s.open(ServoConfig{}, root_, observer()), PwmStatus::ok);
  // A directory in place of duty_cycle: the write fails for root too.
  fs::remove(chan(0, 0) + "/duty_cycle");
  fs::create_directories(chan(0, 0) + "/duty_cycle");
  EXPECT_EQ(s.command(0.5, us(0)), PwmStatus::io_error);
  EXPECT_NE(s.last_error().find(chan(0, 0) + "/duty_cycle"), std::string::npos) << s.last_error();
  EXPECT_NE(s.last_error().find("servo: "), std::string::npos) << s.last_error();
  // A missing file is never created.
  fs::remove(chan(0, 0) + "/duty_cycle");
  EXPECT_EQ(s.command(0.7, us(0)), PwmStatus::channel_missing);
  EXPECT_FALSE(fs::exists(chan(0, 0) + "/duty_cycle"));
}

TEST_F(FakePwmTree, BadConfigurationIsRejectedBeforeAnyWrite) {
  make_chip(0, 1);
  auto bad = [&](ServoConfig c, const char* what) {
    ServoOutput s;
    EXPECT_EQ(s.open(c, root_, observer()), PwmStatus::bad_config) << what;
    EXPECT_NE(s.last_error().find(what), std::string::npos) << s.last_error();
  };
  ServoConfig c;
  c.min_us = 2000;
  bad(c, "min_us must be below max_us");
  c = ServoConfig{};
  c.max_us = 25000;
  bad(c, "max_us must be below the period");
  c = ServoConfig{};
  c.neutral_us = 900;
  bad(c, "neutral_us must be within");
  c = ServoConfig{};
  c.trim_us = 600;
  bad(c, "neutral_us + trim_us");
  c = ServoConfig{};
  c.period_us = 0;
  bad(c, "period_us");
  EXPECT_TRUE(log_.empty());
}

}  // namespace
