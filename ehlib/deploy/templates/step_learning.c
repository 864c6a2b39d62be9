    (void)error;
    return CLAMP(s, NOMINAL(s, j) + FF(s, j));
