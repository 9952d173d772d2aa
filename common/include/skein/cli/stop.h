#pragma once
/// @file
/// The stop request of a process: SIGINT, SIGTERM and SIGHUP only set a flag (the handler prints
/// nothing); loops poll StopRequested().

namespace skein::cli {

/// Installs the SIGINT/SIGTERM/SIGHUP handlers.
void InstallStopHandlers();
/// True once one of those signals arrived (or RequestStop() was called).
bool StopRequested();
/// Sets the flag as a signal would (tests, and a node that decides to end its own run).
void RequestStop();
/// Clears the flag (tests that run several nodes in one process).
void ResetStopRequest();

}  // namespace skein::cli
