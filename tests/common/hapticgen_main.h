// main() of the tests that generate their inputs with hapticgen: argv[1] is
// hapticgen's path, the files go to a fresh temporary folder removed at the
// end.
#pragma once

#include <glib.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace haptic_test {

// Sets *hapticgen and *dir (/tmp/haptic-<tag>-XXXXXX), runs every test.
inline int hapticgen_test_main(int argc, char **argv, const char *tag, std::string *hapticgen,
                               std::string *dir) {
  gst_init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s HAPTICGEN\n", argv[0]);
    return 2;
  }
  *hapticgen = argv[1];
  std::string tmpl = std::string("/tmp/haptic-") + tag + "-XXXXXX";
  *dir = g_mkdtemp(&tmpl[0]);
  const int rc = RUN_ALL_TESTS();
  const std::string cleanup = "rm -rf '" + *dir + "'";
  if (std::system(cleanup.c_str()) != 0)
    std::fprintf(stderr, "could not remove %s\n", dir->c_str());
  return rc;
}

}  // namespace haptic_test
