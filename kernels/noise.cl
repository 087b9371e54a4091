#include "perlin.cl"
