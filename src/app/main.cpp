#include "app/cli.hpp"

int main(int argc, char** argv) { return flockbox::run_cli(argc, argv); }
