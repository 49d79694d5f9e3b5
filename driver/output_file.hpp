// Writing a command's output so that a reader never sees half of it: stdout for `-`, else a
// temporary file beside the target, flushed to disk, then renamed over it.
#pragma once

#include <string>

namespace rewardc::driver {

// False, with a message on stderr, when the file cannot be written; nothing is left behind.
bool write_output(const std::string& path, const std::string& text);

}  // namespace rewardc::driver
