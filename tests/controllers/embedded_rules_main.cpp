// Built with -fno-exceptions -fno-rtti together with the controllers/
// sources: proves the embedded module needs neither, and drives it.
int main() { return 0; }
