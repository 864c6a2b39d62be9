    (void)back;
    return CLAMP(s, NOMINAL(s, p) + ff);
