// Writing a command's output so that a reader never sees half of it and nothing that should
// be written into is destroyed: stdout for `-`; otherwise rewardc/atomic_file.hpp (a device or
// FIFO written directly; a regular file, or a new name, through a temporary file beside it,
// renamed over it, keeping its permissions; a write-protected file refused; a symlink
// followed, so that its target is what is replaced). The same rules hold for checkpoints.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rewardc::driver {

// False, with a message on stderr, when the file cannot be written; nothing is left behind.
bool write_output(const std::string& path, const std::string& text);

// Throws UsageError when `output` names one of `inputs` (the same file, through any path,
// symlink or hard link), before anything is read or written: `compile g.rwd -o g.rwd` would
// replace the spec. `option` names the output in the message (`-o`, `--save`, `path`).
void check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs,
                               std::string_view option = "-o");

// Why an existing `path` would be refused when written (a directory, a write-protected file),
// asked before a long run starts so that its result is not lost at the end; nullopt when it
// can be written or does not exist yet.
std::optional<std::string> write_refusal(const std::string& path);

// Throws UsageError when two outputs of one command name one file: `run --save out -o out`
// would write the summary over the checkpoint.
void check_outputs_differ(const std::string& first, std::string_view first_option,
                          const std::string& second, std::string_view second_option);

}  // namespace rewardc::driver
