"""The stepover task suite, loaded as `dm_control.suite` loads its tasks.

```python
from stepover_suite import suite
env = suite.load("stepover", "walk", task_kwargs={"random": 0})
```

`registry` builds and registers the tasks; `environment` is the `composer.Environment`
they run in; `gymnasium_envs` registers a gymnasium id for every task.
"""

from stepover_suite.suite.registry import ALL_TASKS
from stepover_suite.suite.registry import check_task_kwargs
from stepover_suite.suite.registry import COURSE_BARS
from stepover_suite.suite.registry import COURSE_SPACING
from stepover_suite.suite.registry import crossing_environment
from stepover_suite.suite.registry import DOMAIN
from stepover_suite.suite.registry import load
from stepover_suite.suite.registry import stepover_environment
from stepover_suite.suite.registry import TASKS
from stepover_suite.suite.registry import TASKS_BY_DOMAIN
from stepover_suite.suite.registry import walk
