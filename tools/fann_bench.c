/* FANN 2.2 time per RPROP epoch, for comparison with benches/rprop_mlp.rs:
 * (a) 2-5-2 on 17 samples, (b) 2-32-32-2 on 2000 samples; sigmoid-symmetric units.
 *   double: gcc -O2 -o /tmp/fann_bench tools/fann_bench.c -ldoublefann -lm && /tmp/fann_bench
 *   single: gcc -O2 -DFANN_SINGLE -o /tmp/fann_bench_f32 tools/fann_bench.c -lfann -lm && /tmp/fann_bench_f32
 */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <time.h>
#ifdef FANN_SINGLE
#include "floatfann.h"
#else
#include "doublefann.h"
#endif

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void bench(unsigned int *layers, unsigned int nl, unsigned int k, unsigned int epochs) {
    struct fann *ann = fann_create_standard_array(nl, layers);
    fann_set_activation_function_hidden(ann, FANN_SIGMOID_SYMMETRIC);
    fann_set_activation_function_output(ann, FANN_SIGMOID_SYMMETRIC);
    fann_set_training_algorithm(ann, FANN_TRAIN_RPROP);
    struct fann_train_data *d = fann_create_train(k, layers[0], layers[nl - 1]);
    for (unsigned int i = 0; i < k; i++) {
        double x = sin(0.37 * i), y = cos(0.11 * i);
        d->input[i][0] = x; d->input[i][1] = y;
        d->output[i][0] = 0.5 * x * y; d->output[i][1] = 0.3 * x - 0.2 * y;
    }
    srand(1);
    fann_randomize_weights(ann, -0.1, 0.1);
    for (unsigned int e = 0; e < 10; e++) fann_train_epoch(ann, d);
    double t0 = now();
    for (unsigned int e = 0; e < epochs; e++) fann_train_epoch(ann, d);
    double dt = (now() - t0) / epochs;
    printf("FANN %u", layers[0]);
    for (unsigned int i = 1; i < nl; i++) printf("-%u", layers[i]);
    printf(" on %u samples: %.3f us per epoch\n", k, dt * 1e6);
    fann_destroy_train(d);
    fann_destroy(ann);
}

int main(void) {
    unsigned int a[3] = {2, 5, 2}, b[4] = {2, 32, 32, 2};
    bench(a, 3, 17, 200000);
    bench(b, 4, 2000, 200);
    return 0;
}
