// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/text.h"

#include <gtest/gtest.h>

namespace lrp {
namespace {

TEST(Text, PrintableEscapesEverythingOutsidePrintableAscii) {
    EXPECT_EQ(printable("plain name.lrp"), "plain name.lrp");
    EXPECT_EQ(printable(std::string("a\nb\r\tc\\d") + '\0' + "\x7f\xc3\xa9"), "a\\nb\\r\\tc\\\\d\\x00\\x7f\\xc3\\xa9");
}

TEST(Text, OneLineKeepsTheFirstLineOfAMessage) {
    EXPECT_EQ(one_line("\n  first line  \nsecond"), "first line");
    EXPECT_EQ(one_line("only\r\n"), "only");
    EXPECT_EQ(one_line(""), "unknown error");
    EXPECT_EQ(one_line("\n\n"), "unknown error");
}

}  // namespace
}  // namespace lrp
