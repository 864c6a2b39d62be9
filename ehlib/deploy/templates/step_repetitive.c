    {
        double acc, command;
        unsigned int l, c;
        if (!measured) error = k ? s->e[(k + WIDTH - 1) % WIDTH] : 0.0;
        s->e[k % WIDTH] = error;
        if (k >= PREVIEW(s)) {
            unsigned long long kw = k - PREVIEW(s);
            unsigned int p = (unsigned int)(kw % N);
            acc = WEIGHT(s, p, 0) * s->e[k % WIDTH];
            for (l = 1; l < WIDTH; l++)
                acc = acc + WEIGHT(s, p, l) * s->e[(k + WIDTH - l) % WIDTH];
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
        command = NOMINAL(s, j) + (ff + acc);
#if BOUNDED
        {
            double applied = clamped(s, command);
            if (applied != command) {          /* the memory keeps what was applied */
                acc = (applied - NOMINAL(s, j)) - ff;
                s->u_rep[k % RING] = acc;
            }
            command = applied;
        }
#endif
        s->cur[j] = acc;
        s->has_last = 1;
        s->last_learns = 1;
        s->last_slot = (unsigned int)(k % RING);
        s->last_j = j;
        s->last_base = NOMINAL(s, j);
        s->last_ff = ff;
        s->last_command = command;
        return command;
    }
