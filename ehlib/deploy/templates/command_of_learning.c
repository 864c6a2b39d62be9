    (void)back;
    return CLAMP(s, NOMINAL(s, p) + FF(s, p));
