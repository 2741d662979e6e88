#pragma once
// Reading whole input files and writing outputs atomically: the one place where Baustelle touches
// the file system for its documents (design files, plans, reports, exports).

#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>

namespace baustelle {

/// The bytes of the file at path. Throws InputError(path, "", "cannot read: <reason>").
std::string readTextFile(const std::string& path);

/// Writes the file at path atomically: the bytes go to a temporary file beside it
/// (".NAME.tmp<pid>"), which is flushed to disk (fsync) and renamed over path, so a reader sees
/// the old file or the whole new one, never a part. On any failure the temporary file is removed
/// and InputError(path, "", "cannot write: <reason>") is thrown; a path that names a directory
/// is refused. Temporary files that an earlier, killed writer of the same path left behind
/// (their process no longer exists) are removed first.
void writeFileAtomically(const std::string& path, std::string_view bytes);

/// The same for an output too large to hold in memory: write(out) streams it into the temporary
/// file. An exception from write removes the temporary file and is rethrown.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace baustelle
