// Output files of the host tools: nothing a user already has is lost to a failed or mistaken run.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace sideslip::host {

// Writes FILE through write(path): to a temporary beside FILE under a name of its own
// (".NAME.tmp.PID.N", created exclusively, so a user's FILE.tmp is never touched), renamed onto
// FILE only when write returns; on a failure the temporary is removed, FILE is as it was and
// the error propagates. A symlink's target is replaced, not the link; a FILE that exists and
// is not a regular file (a FIFO, /dev/stdout, a device) is written in place, since renaming
// onto it would replace the device with a file.
void write_file_atomically(const std::filesystem::path& file,
                           const std::function<void(const std::filesystem::path&)>& write);

// write_file_atomically of a text.
void write_text_file(const std::filesystem::path& file, const std::string& text);

// An output option and its path, an input and its path, as the user named them.
using NamedPath = std::pair<std::string, std::filesystem::path>;

// Refuses (InputError) an output that is one of the inputs (an existing file, compared with
// std::filesystem::equivalent, so links and other spellings count) or the same path as another
// output, before anything is written: "option --output: FILE is also --dataset's t.txt".
// Also refused then: an output that is a folder, and (folders_exist) one in a folder that does
// not exist; simulate's files are in the folder it creates.
void refuse_output_clashes(const std::vector<NamedPath>& outputs,
                           const std::vector<NamedPath>& inputs, bool folders_exist = true);

// The files of a drive folder that a run reads (the Stanford layout's column files), as
// inputs for refuse_output_clashes: option --dataset, name "DIR/t.txt".
std::vector<NamedPath> dataset_inputs(const std::string& option, const std::filesystem::path& dir);

}  // namespace sideslip::host
