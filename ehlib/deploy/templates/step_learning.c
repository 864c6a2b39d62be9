    s->k = k + 1;
    (void)measured_output;
    return NOMINAL_INPUT[j] * NOMINAL_INPUT_SCALE + FEEDFORWARD[j] * FEEDFORWARD_SCALE;
