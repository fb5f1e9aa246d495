/* Reference traces from real FANN 2.2 (Debian libfann-dev) for rprop-mlp's FANN-compatible mode.
 *
 * Reads from stdin: "layers L n0 n1 ... nL-1", "steepness S", "output tanh|linear", "errorfunc tanh|linear",
 * "samples K", K lines of n0 inputs then nL-1 outputs, "weights W", W weights (FANN order), "epochs E".
 * Trains with FANN_TRAIN_RPROP: sigmoid-symmetric hidden neurons with steepness S; outputs
 * sigmoid-symmetric with steepness S, or FANN_LINEAR with steepness 1; FANN's tanh or linear error
 * function. Prints one line per
 * epoch "mse <value>" (the value fann_train_epoch returns) and finally "weights <W values>", all
 * with %.17g. Built and run by tools/fann_reference.py, once per precision.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
/* -DFANN_SINGLE builds against floatfann (fann_type = float, link -lfann), else doublefann. */
#ifdef FANN_SINGLE
#include "floatfann.h"
#else
#include "doublefann.h"
#endif

/* Reads one number as double and stores it as fann_type (a C cast: round to nearest). */
static int read_value(fann_type *out) {
    double v;
    if (scanf("%lf", &v) != 1) return 0;
    *out = (fann_type) v;
    return 1;
}

int main(void) {
    unsigned int L, layers[16], K, W, E, i, j, k;
    if (scanf(" layers %u", &L) != 1 || L < 2 || L > 16) return 2;
    for (i = 0; i < L; i++) if (scanf("%u", &layers[i]) != 1) return 2;
    struct fann *ann = fann_create_standard_array(L, layers);
    fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
    fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
    fann_set_training_algorithm(ann, FANN_TRAIN_RPROP);
    double steepness;
    if (scanf(" steepness %lf", &steepness) != 1) return 2;
    fann_set_activation_steepness_hidden(ann, (fann_type) steepness);
    fann_set_activation_steepness_output(ann, (fann_type) steepness);
    char output[16], errorfunc[16];
    if (scanf(" output %15s errorfunc %15s", output, errorfunc) != 2) return 2;
    if (strcmp(output, "linear") == 0) {
        fann_set_activation_function_output(ann, FANN_LINEAR);
        fann_set_activation_steepness_output(ann, 1);
    } else if (strcmp(output, "tanh") != 0) return 2;
    if (strcmp(errorfunc, "linear") == 0) fann_set_train_error_function(ann, FANN_ERRORFUNC_LINEAR);
    else if (strcmp(errorfunc, "tanh") != 0) return 2;
    if (scanf(" samples %u", &K) != 1) return 2;
    struct fann_train_data *data = fann_create_train(K, layers[0], layers[L - 1]);
    for (k = 0; k < K; k++) {
        for (j = 0; j < layers[0]; j++) if (!read_value(&data->input[k][j])) return 2;
        for (j = 0; j < layers[L - 1]; j++) if (!read_value(&data->output[k][j])) return 2;
    }
    if (scanf(" weights %u", &W) != 1 || W != fann_get_total_connections(ann)) return 3;
    for (i = 0; i < W; i++) if (!read_value(&ann->weights[i])) return 2;
    if (scanf(" epochs %u", &E) != 1) return 2;
    for (i = 0; i < E; i++) printf("mse %.17g\n", fann_train_epoch(ann, data));
    printf("weights");
    for (i = 0; i < W; i++) printf(" %.17g", (double) ann->weights[i]);
    printf("\n");
    fann_destroy_train(data);
    fann_destroy(ann);
    return 0;
}
