    {
        double u = (s->k >= back) ? s->u_rep[(s->k - back) % RING] : 0.0;
        return CLAMP(s, NOMINAL(s, p) + (ff + u));
    }
