// A volume read in a child process, so that a reader library that asserts,
// crashes or throws on a file ends that process and not its caller (a
// server holding other users' volumes, the CLI). Debian builds GDCM with
// its assertions on, and its codecs assert on damaged compressed pixel
// data that no check of ours can rule out; the DICOM reader therefore runs
// GDCM only this way, and ariso-server reads every catalog volume in a new
// process (ReadInNewProcess).
//
// ReadIsolated(what, read, options) forks; the child calls read(child
// options) and sends the volume, or its error, back through a pipe, then
// ends. The child's options are `options` with a monitor that forwards
// "read" progress to options.monitor; cancelling options.monitor kills the
// child (Cancelled). The child must not use the caller's threads (TBB): the
// readers of volumes/ do not. Called in a child, ReadIsolated reads in place.
// Fork only where no other thread may hold a lock the child needs (the CLI
// reads before it starts any); elsewhere use ReadInNewProcess.
//
// Errors: the read's own, as it returned them; InvalidArgument naming
// `what` (and, when the read called NoteReading, the file it was reading)
// when the child died (the signal, and the last line it wrote to stderr,
// GDCM's assertion for example) or ended without an answer; Internal when
// no process could be started. Memory: the caller holds the samples once
// (read straight into the grid's vector); the child's copy ends with it.
//
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadIsolated(folder, [&](const ReadOptions& o) {
//     return ReadSeries(folder, files, o); }, options));
#pragma once

#include <string>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

absl::StatusOr<Volume> ReadIsolated(const std::string& what,
                                    absl::FunctionRef<absl::StatusOr<Volume>(const ReadOptions&)> read,
                                    const ReadOptions& options);

// The same read done by a program started afresh (posix_spawn of `argv`,
// argv[0] a path), for callers that run other threads: a fork copies the
// locks those threads hold, and its child can wait on one forever (under
// ASan the server's reader children did, on the allocator's). The program
// must answer with ServeIsolatedRead.
absl::StatusOr<Volume> ReadInNewProcess(const std::string& what, const std::vector<std::string>& argv,
                                        const ReadOptions& options);
// In a program started by ReadInNewProcess: reads, answers, and ends.
[[noreturn]] void ServeIsolatedRead(absl::FunctionRef<absl::StatusOr<Volume>(const ReadOptions&)> read,
                                    const ReadOptions& options);

namespace io_internal {
// In a ReadIsolated child: tells the parent which file the read is on, for
// its error should the child die there. Elsewhere it does nothing.
void NoteReading(const std::string& file);
}  // namespace io_internal

}  // namespace ariso
