// A whole job run in process on the image in simavr: the test client of sim/ (JobClient) talks to
// AvrMachine through its byte queues, in simulated time. Used by the HIL tests and hil_figures.
#pragma once

#include <cstdint>
#include <vector>

#include "autoseal/core/controller.h"
#include "autoseal/sim/avr_machine.h"
#include "autoseal/sim/job_client.h"

namespace autoseal::sim::hil {

struct JobRun {
  bool done = false;
  std::vector<core::CodeDone> executed;
  uint64_t sim_ms = 0;  // simulated time the job took, connect to last code
};

// Runs `codes` on `m` until the client is done or `max_ms` of simulated time have passed, then
// `settle_ms` more so the carriage comes to rest.
inline JobRun run_job(AvrMachine& m, const std::vector<DirectionCode>& codes, uint64_t max_ms,
                      uint32_t settle_ms = 300) {
  JobRun run;
  m.set_code_done([&](const core::CodeDone& d) { run.executed.push_back(d); });
  JobClient client([&](const uint8_t* data, size_t size) { m.host_write(data, size); }, codes);
  const uint64_t start = m.elapsed_ms();
  while (!client.done() && !client.failed() && m.elapsed_ms() - start < max_ms) {
    m.step();
    const std::vector<uint8_t> bytes = m.host_read();
    client.on_bytes(bytes.data(), bytes.size());
    client.poll(m.elapsed_ms());
  }
  run.done = client.done();
  run.sim_ms = m.elapsed_ms() - start;
  m.run_ms(settle_ms);
  m.set_code_done({});
  return run;
}

}  // namespace autoseal::sim::hil
