/* Keeps racs_test_support a valid library when no helper file exists yet. */
typedef int racs_test_support_empty_;
