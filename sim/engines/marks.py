"""The step before each velocity read (PyRunner ``velocity_mark``): YADE has no bulk velocity
accessor, so ``BodyTable.mark_velocities`` sets the reference positions a step before the
engines that read velocities run (the fluid coupling, the reporters), and their read is the
step's displacement / dt (``sim.bulk``). Runs after those engines and before NewtonIntegrator."""


class VelocityMarks:
    def __init__(self, debris, consumer_labels, engine_label="velocity_mark"):
        self.debris = debris          # removal.DebrisAccounting: its table is replaced on restore
        self.consumer_labels = tuple(consumer_labels)
        self.engine_label = engine_label

    def first_period(self, consumers):
        """The mark engine's first iterPeriod, from the consumer engines (not yet in O):
        a step before the first of their periods."""
        return max(1, min(e.iterPeriod for e in consumers) - 1)

    def __call__(self):
        from yade import O
        self.debris.table.mark_velocities()
        now = O.iter
        due = []
        for label in self.consumer_labels:
            e = O.labeledEngine(label)
            if e.dead or e.iterPeriod <= 0:
                continue
            nxt = e.iterLast + e.iterPeriod
            if nxt <= now + 1:            # the read this mark serves, or one already past
                nxt += e.iterPeriod * ((now + 1 - nxt) // e.iterPeriod + 1)
            due.append(nxt)
        if due:
            O.labeledEngine(self.engine_label).iterPeriod = max(1, min(due) - 1 - now)
