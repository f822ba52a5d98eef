/* The whole FMI 2.0 FMU as one translation unit, for static linking: compile this file alone (not with the
 * other .c files) with -DFMI2_FUNCTION_PREFIX=<prefix>_ and every FMI function is named <prefix>_fmi2...,
 * while the internal functions are static (BUR_API), so several FMUs link into one program.
 *   cc -c -DFMI2_FUNCTION_PREFIX=Burrower_ -I. static_fmi2.c -o burrower_fmi2.o
 */
#define BUR_API static
#include "burrower.c"
#include "cosim.c"
#include "model.c"
#include "fmi2.c"
