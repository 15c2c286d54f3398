// riverblock — SIGTERM / SIGINT as a request to stop cleanly (docs/checkpoint.md).
//
// Batch schedulers send SIGTERM some time before the wall-time limit (Ctrl-C sends SIGINT). The
// handler only stores the signal number in a lock-free atomic flag (async-signal-safe); the
// driver polls stop_signal() once per step, agrees on it over the ranks, writes a checkpoint,
// flushes its outputs and returns. A second signal of the same kind while the first is being
// handled restores the default action and re-raises it: the process then ends at once.
#pragma once

namespace rb {

/// Install the handlers for SIGTERM and SIGINT (call after MPI/PETSc initialisation, which may
/// install their own). Idempotent.
void install_stop_signal_handlers();
/// The signal received (SIGTERM, SIGINT), 0 if none.
int stop_signal();
/// "SIGTERM", "SIGINT" or "signal N".
const char* stop_signal_name(int sig);
/// Tests: pretend that `sig` was received (0 clears it).
void set_stop_signal_for_test(int sig);

}  // namespace rb
