    double acc;
    unsigned int l, c;
    s->k = k + 1;
    s->e[k % WIDTH] = REFERENCE[j] * REFERENCE_SCALE - measured_output;
    if (k >= L) {
        unsigned long long kw = k - L;
        unsigned int p = (unsigned int)(kw % N);
        acc = (WEIGHTS[p][0] * WEIGHTS_SCALE) * s->e[k % WIDTH];
        for (l = 1; l < WIDTH; l++)
            acc = acc + (WEIGHTS[p][l] * WEIGHTS_SCALE) * s->e[(k + WIDTH - l) % WIDTH];
        s->w[kw % RING] = acc;
    }
    {
        unsigned long long first = k + 1;      /* k - N - H, modulo RING */
        unsigned int i = (unsigned int)(first % RING);
        acc = (Q[0] * Q_SCALE) * (s->u_rep[i] + s->w[i]);
        for (c = 1; c <= 2 * H; c++) {
            i = (unsigned int)((first + c) % RING);
            acc = acc + (Q[c] * Q_SCALE) * (s->u_rep[i] + s->w[i]);
        }
    }
    s->u_rep[k % RING] = acc;
    return NOMINAL_INPUT[j] * NOMINAL_INPUT_SCALE + (FEEDFORWARD[j] * FEEDFORWARD_SCALE + acc);
