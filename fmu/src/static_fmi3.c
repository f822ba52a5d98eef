/* The whole FMI 3.0 FMU as one translation unit, for static linking: compile this file alone (not with the
 * other .c files) with -DFMI3_FUNCTION_PREFIX=<prefix>_ and every FMI function is named <prefix>_fmi3...,
 * while the internal functions are static (BUR_API), so several FMUs link into one program.
 *   cc -c -DFMI3_FUNCTION_PREFIX=Burrower_ -I. static_fmi3.c -o burrower_fmi3.o
 */
#define BUR_API static
#include "burrower.c"
#include "cosim.c"
#include "model.c"
#include "fmi3.c"
