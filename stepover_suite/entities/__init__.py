"""composer entities: the quadruped walker, its IR rangefinder array, and the arena
with its bars. Each owns its MJCF, element handles, observables and action path."""
