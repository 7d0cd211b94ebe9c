// The verdict alone: for each way a job ends, the exit code, the message's resume hint and the
// outcome's fields.
#include "autoseal/sender/verdict.h"

#include <gtest/gtest.h>

#include "part_fixture.h"

namespace autoseal::sender {
namespace {

using testing::status_of;

JobTally tally(uint32_t done, uint32_t acked, bool started = true) {
  return JobTally{10, 200, done, acked, started};
}

bool says(const Ending& e, const std::string& text) { return e.message.find(text) != std::string::npos; }

TEST(Verdict, TheResumeHintNamesTheFirstCodeNotKnownExecuted) {
  EXPECT_EQ(Verdict::resume_hint(tally(57, 80)),
            "Put the robot back at the start of code 57 and resume with --resume-from 57.");
  EXPECT_EQ(Verdict::resume_hint(tally(10, 10, false)), "") << "nothing to resume before START";
}

TEST(Verdict, EveryCodeExecutedIsDone) {
  Verdict v;
  const Ending e = v.job_over(tally(200, 200), ControllerState::kIdle, std::nullopt);
  EXPECT_EQ(e.code, ExitCode::kDone);
  EXPECT_TRUE(says(e, "codes 10..199 executed (190 codes)"));
  EXPECT_TRUE(v.outcome().motors_off_confirmed);
  v.close(e, tally(200, 200));
  EXPECT_EQ(v.outcome().code, ExitCode::kDone);
  EXPECT_EQ(v.outcome().done_index, 200u);
  EXPECT_TRUE(v.outcome().job_started);
}

TEST(Verdict, AJobLeftWithoutAFaultIsAControllerFaultWithTheHint) {
  Verdict v;
  const Ending e = v.job_over(tally(120, 150), ControllerState::kIdle, std::nullopt);
  EXPECT_EQ(e.code, ExitCode::kControllerFault);
  EXPECT_TRUE(says(e, "without a fault"));
  EXPECT_TRUE(says(e, "--resume-from 120"));
  EXPECT_FALSE(v.outcome().fault.has_value());
}

TEST(Verdict, AFaultNamesTheFaultAndTheIndex) {
  Verdict v;
  StatusMsg last = status_of(ControllerState::kFault, 90, 100, 200);
  last.fault = FaultCode::kStallX;
  const Ending e = v.job_over(tally(90, 100), ControllerState::kFault, last);
  EXPECT_EQ(e.code, ExitCode::kControllerFault);
  EXPECT_EQ(v.outcome().fault, FaultCode::kStallX);
  EXPECT_TRUE(v.outcome().motors_off_confirmed);
  EXPECT_TRUE(says(e, fault_code_name(FaultCode::kStallX)));
  EXPECT_TRUE(says(e, "--resume-from 90"));
  EXPECT_TRUE(says(e, "--clear-fault"));
}

TEST(Verdict, AResetTakesThePlausibleExactIndexFromTheRestartReport) {
  Verdict v;
  JobTally t = tally(30, 60);
  const Ending e = v.controller_reset(t, 0xBEEF, "an unsolicited HELLO", 42u);
  EXPECT_EQ(e.code, ExitCode::kControllerReset);
  EXPECT_EQ(t.done_index, 42u);
  EXPECT_TRUE(v.outcome().done_index_exact);
  EXPECT_EQ(v.outcome().new_session_id, 0xBEEFu);
  EXPECT_FALSE(v.outcome().motors_off_confirmed);
  EXPECT_TRUE(says(e, "--resume-from 42"));
}

TEST(Verdict, AResetIgnoresAnImplausibleIndexAndSaysWhatMayHaveRun) {
  for (const uint32_t wrong : {20u, 201u}) {  // below what is known done; beyond the job
    Verdict v;
    JobTally t = tally(30, 60);
    const Ending e = v.controller_reset(t, 0xBEEF, "a frame from another session", wrong);
    EXPECT_EQ(t.done_index, 30u);
    EXPECT_FALSE(v.outcome().done_index_exact);
    EXPECT_TRUE(says(e, "codes 30..59 had reached it and may have run"));
    EXPECT_TRUE(says(e, "--resume-from 30"));
  }
  Verdict v;
  JobTally t = tally(30, 30);
  EXPECT_TRUE(says(v.controller_reset(t, 1, "x", std::nullopt), "Codes below 30 are known executed. Put"));
}

TEST(Verdict, AnAbortEndsWithItsOwnCodeOnceTheMotorsAreOff) {
  Verdict v;
  v.begin_abort(ExitCode::kLinkLost, "link lost: no valid frame");
  const Ending e = v.abort_confirmed(ControllerState::kIdle, std::nullopt);
  EXPECT_EQ(e.code, ExitCode::kLinkLost);
  EXPECT_EQ(e.message, "link lost: no valid frame; motors off confirmed (controller IDLE)");
  EXPECT_TRUE(v.outcome().motors_off_confirmed);

  Verdict user;
  user.begin_abort(ExitCode::kAborted, "aborted by the user");
  EXPECT_EQ(user.abort_confirmed(ControllerState::kFault, FaultCode::kEmergencyStop).code, ExitCode::kAborted);
  EXPECT_EQ(user.outcome().fault, FaultCode::kEmergencyStop);
}

TEST(Verdict, AnUnconfirmedAbortIsALostLinkWithAWarning) {
  Verdict user;
  user.begin_abort(ExitCode::kAborted, "aborted by the user");
  const Ending e = user.abort_unconfirmed();
  EXPECT_EQ(e.code, ExitCode::kLinkLost);
  EXPECT_TRUE(says(e, "ABORT was NOT confirmed"));
  EXPECT_FALSE(user.outcome().motors_off_confirmed);
  EXPECT_EQ(user.interrupt_gave_up().code, ExitCode::kAborted);

  Verdict broken;
  broken.begin_abort(ExitCode::kPortError, "the controller refused PAUSE");
  EXPECT_EQ(broken.abort_unconfirmed().code, ExitCode::kPortError) << "the reason to abort stays";
}

TEST(Verdict, APortFailureIsALostLinkUnlessAnAbortForAnotherReasonWaited) {
  Verdict v;
  const Ending lost = v.port_failed("device unplugged", tally(77, 90), false);
  EXPECT_EQ(lost.code, ExitCode::kLinkLost);
  EXPECT_TRUE(says(lost, "device unplugged"));
  EXPECT_TRUE(says(lost, "--resume-from 77"));
  v.begin_abort(ExitCode::kPortError, "protocol");
  EXPECT_EQ(v.port_failed("x", tally(77, 90), true).code, ExitCode::kPortError);
  Verdict user;
  user.begin_abort(ExitCode::kAborted, "aborted by the user");
  EXPECT_EQ(user.port_failed("x", tally(77, 90), true).code, ExitCode::kLinkLost);
}

TEST(Verdict, BeforeTheJobNothingIsToResume) {
  Verdict v;
  const Ending e = v.stopped_before_job(ExitCode::kAborted, "aborted by the user", ControllerState::kIdle);
  EXPECT_EQ(e.message, "aborted by the user (before any job started)");
  EXPECT_TRUE(v.outcome().motors_off_confirmed);
  EXPECT_EQ(v.fault_before_job(FaultCode::kStallY, InternalFault::kNone).code, ExitCode::kControllerFault);
  EXPECT_EQ(v.outcome().fault, FaultCode::kStallY);
}

TEST(Verdict, AnInternalFaultSaysWhyInWords) {
  Verdict v;
  StatusMsg last;
  last.state = ControllerState::kFault;
  last.fault = FaultCode::kInternal;
  last.internal_fault = InternalFault::kTxRingFull;
  const Ending e = v.job_over(tally(120, 150), ControllerState::kFault, last);
  EXPECT_EQ(e.code, ExitCode::kControllerFault);
  EXPECT_TRUE(says(e, "controller FAULT: internal: no room in the TX ring for a reply")) << e.message;
  EXPECT_EQ(v.outcome().internal_fault, InternalFault::kTxRingFull);

  Verdict before;
  const Ending b = before.fault_before_job(FaultCode::kInternal, InternalFault::kCompletionMismatch);
  EXPECT_TRUE(says(b, "FAULT (internal: completed codes do not reach their target)")) << b.message;
  EXPECT_EQ(before.outcome().internal_fault, InternalFault::kCompletionMismatch);
}

}  // namespace
}  // namespace autoseal::sender
