// Text from outside made safe to log (printable) and the names afford accepts (is_name).
#include <gtest/gtest.h>

#include <string>

#include "afford/common/error.hpp"

using afford::is_name;
using afford::printable;

TEST(Printable, EscapesWhatCouldForgeALogLineAndCutsLongText) {
  EXPECT_EQ(printable("G-Pr"), "G-Pr");
  // A label with a newline, an ANSI colour and a backslash: one line, nothing interpreted.
  EXPECT_EQ(printable("Sp\n[12:00:00] [info] fake\x1b[31m\\"), "Sp\\n[12:00:00] [info] fake\\x1b[31m\\\\");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("caf\xc3\xa9"), "caf\\xc3\\xa9");
  const std::string huge(8 << 20, 'x');
  const std::string cut = printable(huge, 10);
  EXPECT_EQ(cut, "xxxxxxxxxx...(+8388598 bytes)");
  EXPECT_EQ(printable("exactly10!", 10), "exactly10!");
}

TEST(IsName, AcceptsLabelsAndNamesRefusesTheRest) {
  EXPECT_TRUE(is_name("Bi-G-Al-Pr", 32, "-"));
  EXPECT_TRUE(is_name("left_hand", 64, "_"));
  EXPECT_FALSE(is_name("", 32, "-"));
  EXPECT_FALSE(is_name(std::string(33, 'a'), 32, "-"));
  EXPECT_FALSE(is_name("Sp\n", 32, "-"));
  EXPECT_FALSE(is_name("G Pr", 32, "-"));
  EXPECT_FALSE(is_name("left_hand", 64, "-"));
}
