// SPDX-License-Identifier: BSD-3-Clause
// Text that goes into a one-line message: whatever a file name, a channel name or a library's
// error holds (newlines, control bytes, invalid UTF-8), the message stays one printable line.
// Messages are built raw and escaped once, where they leave the program: the CLI's report_error
// and the plugin's errorfmt.
#pragma once

#include <string>
#include <string_view>

namespace lrp {

// `text` with every byte outside printable ASCII written as an escape (\n, \r, \t, \\, \xNN).
std::string printable(std::string_view text);

// A library's error message as one line: its first non-empty line, trailing blanks dropped;
// "unknown error" when there is none.
std::string one_line(std::string_view message);

}  // namespace lrp
