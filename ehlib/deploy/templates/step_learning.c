    (void)error;
    {
        double command = CLAMP(s, NOMINAL(s, j) + ff);
        s->has_last = 1;
        s->last_learns = 1;
        s->last_slot = 0;
        s->last_j = j;
        s->last_base = NOMINAL(s, j);
        s->last_ff = ff;
        s->last_command = command;
        return command;
    }
