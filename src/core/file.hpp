#pragma once
// Reading whole input files and writing outputs atomically: the one place where Baustelle touches
// the file system for its documents (design files, plans, reports, exports).

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>

#include "core/limits.hpp"

namespace baustelle {

/// The bytes of the regular file at path, of at most max_bytes (core/limits.hpp has the limit of
/// each kind of file). Anything else is refused at once, before a byte is read: a directory, a
/// device (/dev/zero, /dev/urandom), a FIFO or a socket (opened without blocking, so a FIFO
/// without a writer does not hang), a larger file. Throws InputError(path, "", "cannot read:
/// <reason>").
std::string readTextFile(const std::string& path, std::size_t max_bytes = limits::kDefaultBytes);

/// relative lexically normalised ("a/./b/../c" -> "a/c") when it names something inside the folder
/// it is relative to: not absolute, not empty, no ".." leading out. nullopt otherwise. For paths
/// that a document names (a plan's robots.*.urdf, relative to the data directory).
std::optional<std::string> pathBelow(const std::string& relative);

/// Whether path lies inside folder (or is it), both made absolute against the working directory
/// and normalised lexically (symbolic links are not followed: the question is where the names
/// lead, and a link the user made is theirs).
bool isInsideFolder(const std::string& path, const std::string& folder);

/// Writes the file at path atomically: the bytes go to a temporary file beside it
/// (".NAME.tmp<pid>"), which is flushed to disk (fsync) and renamed over path, so a reader sees
/// the old file or the whole new one, never a part. On any failure the temporary file is removed
/// and InputError(path, "", "cannot write: <reason>") is thrown; a path that names a directory,
/// a device (/dev/null), a FIFO or a socket is refused (the rename would replace it). Temporary
/// files that an earlier, killed writer of the same path left behind (their process no longer
/// exists) are removed first.
void writeFileAtomically(const std::string& path, std::string_view bytes);

/// Throws what writeFileAtomically(path, ...) would throw before writing a byte (no file name, a
/// directory, a device or FIFO, a missing folder): for a command that writes only after a long
/// computation.
void requireWritable(const std::string& path);

/// The same for an output too large to hold in memory: write(out) streams it into the temporary
/// file. An exception from write removes the temporary file and is rethrown.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Appends bytes to the end of the regular file at path (which must exist) and flushes them to
/// disk (fdatasync) before it returns: for a journal (plan/plan_io.hpp), whose reader detects
/// a last record that a kill cut short. Throws InputError(path, "", "cannot write: <reason>").
void appendToFile(const std::string& path, std::string_view bytes);

/// Removes the file at path if there is one (an output made obsolete, such as a finished plan's
/// journal). Throws InputError(path, "", "cannot remove: <reason>") when it exists and stays.
void removeFile(const std::string& path);

}  // namespace baustelle
