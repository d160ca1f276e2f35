// `salsa <command> [options]`: dispatches to the commands; no model logic here.
#include <iostream>
int main() { std::cout << "salsa\n"; return 0; }
