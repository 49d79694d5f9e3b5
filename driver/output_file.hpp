// Writing a command's output so that a reader never sees half of it and nothing that should
// be written into is destroyed: stdout for `-`; a device or FIFO written directly; a regular
// file (or a new name) through a temporary file beside it, flushed, then renamed over it; a
// symlink followed, so that its target is what is replaced.
#pragma once

#include <string>
#include <vector>

namespace rewardc::driver {

// False, with a message on stderr, when the file cannot be written; nothing is left behind.
bool write_output(const std::string& path, const std::string& text);

// Throws UsageError when `output` names one of `inputs` (the same file, through any path or
// link), before anything is read or written: `compile g.rwd -o g.rwd` would replace the spec.
void check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs);

}  // namespace rewardc::driver
