// sealsend's job log (issue 12, item 7), as the user runs it against sealsim over a real pty: a
// completed job appends one record with the codes file's SHA-256 (computed here by sha256sum),
// its code count, the codes executed and the prediction --dry-run makes with the same settings,
// and a second job a second line; a Ctrl-C'd job records the abort and the codes executed so far
// in the machine's default log under $XDG_STATE_HOME; a pause and resume is recorded with its
// index and reason; a job an e-stop ends records the fault at the index the codes stopped; a
// log that cannot be written is a warning and the job still exits 0;
// --no-job-log writes nothing. The runs that need the controller core's homing skip, saying so,
// until that part is merged.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "sealsend_harness.h"

namespace autoseal::sender::testing {
namespace {

// The file's SHA-256 as coreutils' sha256sum prints it: another implementation than sealsend's.
std::string sha256sum_of(const std::string& path) {
  FILE* pipe = ::popen(("sha256sum '" + path + "'").c_str(), "r");
  if (pipe == nullptr) return "";
  char hex[65] = {};
  const size_t n = std::fread(hex, 1, 64, pipe);
  ::pclose(pipe);
  return std::string(hex, n);
}

// The job log's lines, each parsed (a line that is not JSON is a discarded value).
std::vector<nlohmann::json> log_records(const std::string& path) {
  std::vector<nlohmann::json> records;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) records.push_back(nlohmann::json::parse(line, nullptr, false));
  return records;
}

// $XDG_STATE_HOME for the sealsend runs of one test (the children inherit it), restored after.
class StateHome {
 public:
  explicit StateHome(const std::string& path) {
    if (const char* old = std::getenv("XDG_STATE_HOME")) old_ = old;
    ::setenv("XDG_STATE_HOME", path.c_str(), 1);
  }
  ~StateHome() {
    if (old_) {
      ::setenv("XDG_STATE_HOME", old_->c_str(), 1);
    } else {
      ::unsetenv("XDG_STATE_HOME");
    }
  }
  StateHome(const StateHome&) = delete;
  StateHome& operator=(const StateHome&) = delete;

 private:
  std::optional<std::string> old_;
};

// Where the machine's log of a pty port goes: its path without /dev/, '/' made '_'.
std::string default_log_of(const std::string& state, const std::string& pty) {
  std::string machine = pty.substr(std::string("/dev/").size());
  std::replace(machine.begin(), machine.end(), '/', '_');
  return state + "/autoseal/jobs/" + machine + ".jsonl";
}

bool iso8601_utc_ms(const std::string& text) {
  static const std::regex form(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}\.\d{3}Z)");
  return std::regex_match(text, form);
}

// --- without a controller -----------------------------------------------------------------------

TEST(SealsendJobLog, DryRunWithAJobLogOptionIsAUsageErrorAndTheTwoOptionsExcludeEachOther) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 10, 1);
  const SendResult dry = run_sealsend(dir, {"--dry-run", "--job-log", dir.file("log.jsonl"), dir.file("job.txt")},
                                      seconds(10));
  EXPECT_EQ(dry.code, 2);
  EXPECT_TRUE(contains(dry.err, "--dry-run runs none")) << dry.err;
  const SendResult both = run_sealsend(
      dir, {"--port", "/dev/null", "--job-log", dir.file("log.jsonl"), "--no-job-log", dir.file("job.txt")},
      seconds(10));
  EXPECT_EQ(both.code, 2);
  EXPECT_TRUE(contains(both.err, "excludes")) << both.err;
  EXPECT_FALSE(fs::exists(dir.file("log.jsonl")));
}

// --- against sealsim ----------------------------------------------------------------------------

TEST(SealsendJobLogSim, ACompletedJobAppendsOneRecordAndASecondJobASecondLine) {
  TempDir dir;
  const std::string job = dir.file("job.txt");
  write_codes(job, 200, 71);
  const std::string log = dir.file("machine.jsonl");
  Sealsim sim(dir, {"--speed", "20", "--seed", "71"});
  const SendResult first = run_sealsend(dir, {"--port", sim.pty(), "--home", "--json", "--job-log", log, job},
                                        seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(first);
  ASSERT_EQ(first.code, 0) << first.err;
  std::vector<nlohmann::json> records = log_records(log);
  ASSERT_EQ(records.size(), 1u);
  const nlohmann::json& r = records[0];
  ASSERT_TRUE(r.is_object()) << "not a JSON object";
  EXPECT_EQ(r.value("schema", ""), "autoseal-job-log 1");
  const nlohmann::json& codes = r["codes_file"];
  EXPECT_EQ(codes.value("path", ""), fs::absolute(job).lexically_normal().string());
  const std::string hash = sha256sum_of(job);
  ASSERT_EQ(hash.size(), 64u) << "sha256sum did not answer";
  EXPECT_EQ(codes.value("sha256", ""), hash);
  EXPECT_EQ(codes.value("bytes", 0u), fs::file_size(job));
  EXPECT_EQ(codes.value("codes", 0u), 200u);
  EXPECT_EQ(r.value("first_index", 99u), 0u);
  EXPECT_EQ(r.value("codes_executed", 0u), 200u);
  EXPECT_EQ(r.value("done_index", 0u), 200u);
  EXPECT_EQ(r["outcome"].value("exit_code", -1), 0);
  EXPECT_EQ(r["outcome"].value("result", ""), "done");
  EXPECT_EQ(r.value("port", ""), sim.pty());
  EXPECT_EQ(r.value("machine_from", ""), "port");
  const auto hello = hello_of(first.out);
  ASSERT_TRUE(hello);
  EXPECT_EQ(r["controller"].value("session_id", 0u), hello->session_id);
  EXPECT_FALSE(r["controller"].value("firmware", "").empty());
  EXPECT_TRUE(iso8601_utc_ms(r.value("start_time", ""))) << r.value("start_time", "");
  EXPECT_TRUE(iso8601_utc_ms(r.value("end_time", ""))) << r.value("end_time", "");
  EXPECT_LE(r.value("start_time", ""), r.value("end_time", ""));
  EXPECT_EQ(r.value("pause_count", 99u), 0u);
  EXPECT_TRUE(r["faults"].is_array() && r["faults"].empty()) << r.dump();
  EXPECT_GT(r["measured"].value("run_s", 0.0), 0.0) << r.dump();
  // sealsim's controller runs the default settings (no EEPROM file): the record's prediction is
  // the dry run's with the defaults, to the digit.
  const SendResult dry = run_sealsend(dir, {"--dry-run", "--json", job}, seconds(30));
  ASSERT_EQ(dry.code, 0) << dry.err;
  const nlohmann::json predicted = json_lines(dry.out).at(0)["predicted"];
  ASSERT_TRUE(r["predicted"].is_object()) << r.dump();
  EXPECT_EQ(r["predicted"].value("settings", ""), "the controller's");
  EXPECT_GT(r["predicted"].value("time_s", 0.0), 0.0);
  EXPECT_DOUBLE_EQ(r["predicted"].value("time_s", 0.0), predicted.value("time_s", -1.0));
  EXPECT_DOUBLE_EQ(r["predicted"].value("bead_cv", 0.0), predicted.value("bead_cv", -1.0));

  const SendResult second = run_sealsend(dir, {"--port", sim.pty(), "--job-log", log, job}, seconds(120));
  ASSERT_EQ(second.code, 0) << second.err;
  EXPECT_TRUE(contains(second.out, "job record appended to " + log)) << second.out;
  records = log_records(log);
  ASSERT_EQ(records.size(), 2u);
  ASSERT_TRUE(records[1].is_object());
  EXPECT_EQ(records[1]["codes_file"].value("sha256", ""), hash);
  EXPECT_EQ(records[1].value("codes_executed", 0u), 200u);
  EXPECT_LE(records[0].value("end_time", ""), records[1].value("start_time", ""));
}

TEST(SealsendJobLogSim, ACtrlCdJobRecordsTheAbortAndTheCodesExecutedSoFarInTheMachinesLog) {
  TempDir dir;
  StateHome state(dir.file("state"));
  write_codes(dir.file("job.txt"), 3000, 72);
  Sealsim sim(dir, {"--speed", "10", "--seed", "72", "--trace", dir.file("trace.csv")});
  uint32_t done = 0;
  const SendResult r = ctrl_c_mid_job(dir, sim.pty(), 3000, seconds(1), &done);
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 130) << r.err;
  const std::string log = default_log_of(dir.file("state"), sim.pty());
  const std::vector<nlohmann::json> records = log_records(log);
  ASSERT_EQ(records.size(), 1u) << log;
  const nlohmann::json& record = records[0];
  ASSERT_TRUE(record.is_object());
  EXPECT_EQ(record["outcome"].value("exit_code", -1), 130);
  EXPECT_TRUE(record["outcome"].value("motors_off_confirmed", false));
  EXPECT_EQ(record.value("done_index", 0u), done);
  EXPECT_EQ(record.value("codes_executed", 0u), done);
  EXPECT_EQ(record["codes_file"].value("codes", 0u), 3000u);
  EXPECT_TRUE(contains(record.value("resume_command", ""), "--resume-from " + std::to_string(done)))
      << record.dump();
  EXPECT_EQ(record.value("machine", ""), fs::path(log).stem().string());
}

TEST(SealsendJobLogSim, APauseAndResumeIsRecordedWithItsIndexAndReason) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 600, 73);
  const std::string log = dir.file("machine.jsonl");
  const std::string trace = dir.file("trace.csv");
  Sealsim sim(dir, {"--speed", "5", "--seed", "73", "--trace", trace});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--home", "--json", "--job-log", log,
                                          dir.file("job.txt")},
                                    seconds(180), [&](Child& child) {
                                      if (!wait_for_trace(trace, 1, seconds(120), &child)) return;
                                      std::this_thread::sleep_for(milliseconds(500));
                                      child.signal(SIGUSR1);
                                      std::this_thread::sleep_for(milliseconds(1500));
                                      child.signal(SIGUSR2);
                                    });
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<nlohmann::json> records = log_records(log);
  ASSERT_EQ(records.size(), 1u);
  const nlohmann::json& record = records[0];
  ASSERT_TRUE(record.is_object());
  EXPECT_EQ(record.value("pause_count", 0u), 1u) << record.dump();
  ASSERT_EQ(record["pauses"].size(), 1u) << record.dump();
  const nlohmann::json& pause = record["pauses"][0];
  EXPECT_EQ(pause.value("reason", ""), "paused by host");
  EXPECT_GT(pause.value("index", 0u), 0u);
  EXPECT_LT(pause.value("index", 600u), 600u);
  EXPECT_GT(pause.value("held_s", 0.0), 0.5) << record.dump();
  EXPECT_EQ(record.value("codes_executed", 0u), 600u);
}

TEST(SealsendJobLogSim, AJobAFaultEndsRecordsTheFaultWhereTheCodesStopped) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 400, 74);
  const std::string log = dir.file("machine.jsonl");
  const std::string trace = dir.file("trace.csv");
  Sealsim sim(dir, {"--speed", "10", "--seed", "74", "--estop-at-index", "100", "--trace", trace});
  const SendResult r = run_sealsend(
      dir, {"--port", sim.pty(), "--home", "--json", "--job-log", log, dir.file("job.txt")}, seconds(180));
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 4) << r.err;
  const std::vector<nlohmann::json> records = log_records(log);
  ASSERT_EQ(records.size(), 1u) << log;
  const nlohmann::json& record = records[0];
  ASSERT_TRUE(record.is_object());
  EXPECT_EQ(record["outcome"].value("exit_code", -1), 4) << record.dump();
  ASSERT_EQ(record["faults"].size(), 1u) << record.dump();
  const nlohmann::json& fault = record["faults"][0];
  EXPECT_TRUE(contains(fault.value("text", ""), "emergency stop")) << record.dump();
  // The e-stop is pressed as code 99 completes: the codes stop at index 100, and the record
  // says so in its fault and in the codes executed.
  EXPECT_EQ(fault.value("index", 0u), 100u) << record.dump();
  EXPECT_EQ(record.value("done_index", 0u), 100u);
  EXPECT_EQ(record.value("codes_executed", 0u), 100u);
}

TEST(SealsendJobLogSim, AnUnwritableJobLogIsAWarningAndTheJobStillExits0) {
  TempDir dir;
  write_codes(dir.file("job.txt"), 50, 74);
  write_text(dir.file("plain"), "a file, not a folder\n");
  const std::string log = dir.file("plain") + "/machine.jsonl";
  Sealsim sim(dir, {"--speed", "20", "--seed", "74"});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--home", "--job-log", log, dir.file("job.txt")},
                                    seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "sealsend: warning: job log " + log + " not written")) << r.err;
  EXPECT_TRUE(contains(r.err, "Not a directory")) << r.err;
  EXPECT_TRUE(contains(r.out, "job done")) << r.out;
}

TEST(SealsendJobLogSim, NoJobLogWritesNothing) {
  TempDir dir;
  StateHome state(dir.file("state"));
  write_codes(dir.file("job.txt"), 50, 75);
  Sealsim sim(dir, {"--speed", "20", "--seed", "75"});
  const SendResult r = run_sealsend(dir, {"--port", sim.pty(), "--home", "--no-job-log", dir.file("job.txt")},
                                    seconds(120));
  AUTOSEAL_SKIP_WITHOUT_HOMING(r);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir.file("state") + "/autoseal/jobs")) << "a job log was written";
  EXPECT_FALSE(contains(r.out, "job record")) << r.out;
  // The same job without --no-job-log: the machine's log is there (the check above can fail).
  const SendResult logged = run_sealsend(dir, {"--port", sim.pty(), dir.file("job.txt")}, seconds(120));
  ASSERT_EQ(logged.code, 0) << logged.err;
  EXPECT_EQ(log_records(default_log_of(dir.file("state"), sim.pty())).size(), 1u);
}

}  // namespace
}  // namespace autoseal::sender::testing
