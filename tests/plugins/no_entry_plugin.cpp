// A shared library that is not an apnav plugin: it exports a function but no entry point.
extern "C" __attribute__((visibility("default"))) int not_an_apnav_plugin(void) { return 42; }
