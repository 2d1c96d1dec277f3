// A downstream project using the installed herd::control.
#include <control/speed_map.h>

#include <iostream>

int main() {
  const herd::control::SpeedMap map(2, 4, 1.0, 1.0);
  std::cout << "vmax " << map.max_speed() << "\n";
  return map.max_speed() == 4.0 ? 0 : 1;
}
