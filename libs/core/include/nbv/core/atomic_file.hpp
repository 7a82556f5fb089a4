#pragma once
// Whole-file writes that a reader (or a crash) never sees half done.

#include <string>
#include <string_view>

namespace nbv {

/// Writes `bytes` to `path` so that a reader sees the old file or the whole new one: into a
/// temporary file beside it, named uniquely per process and call (two writers of one path never
/// share a temporary), then renamed over `path`. Creates missing parent directories. Throws
/// IoError naming `path` and the system's cause (ENOSPC, EIO, EACCES...) when it cannot be
/// written; the temporary is removed then and the old file is untouched.
void writeFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace nbv
